// dst check, dst make, dst status (and the hidden dst sweep-task that Slurm array
// tasks run): the command-line face of the sweep library.
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "dst/sweep/check.hpp"
#include "dst/sweep/clean.hpp"
#include "dst/sweep/find.hpp"
#include "dst/sweep/make.hpp"
#include "dst/sweep/slurm.hpp"

namespace dst::app {

namespace {

void register_check_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("check", "Validate run, family or workflow files without running anything");
  auto files = std::make_shared<std::vector<std::string>>();
  cmd->add_option("files", *files, "YAML files (run, family or workflow)")->required();
  cmd->callback([files] {
    bool all_ok = true;
    for (const std::string& file : *files) {
      sweep::CheckOutcome outcome = sweep::CheckFile(file);
      if (outcome.ok) {
        fmt::print("{}: ok ({})\n", file, outcome.kind);
      } else {
        all_ok = false;
        fmt::print(stderr, "{}\n", outcome.error);
      }
    }
    exit_code() = all_ok ? kExitOk : kExitBadInput;
  });
}

struct MakeArgs {
  std::vector<std::string> positional;  // [WORKFLOW.yaml] [TARGET...]
  sweep::MakeOptions options;
  std::string backend = "local";
  std::string partition, account, time, memory;
  int runs_per_task = 0, max_parallel = 0;
  bool old_force = false;  // --force: refused, it meant --max-runs before and --forceall to Snakemake users
};

// `--force` lifted the expansion limit until it was renamed; to a Snakemake user it
// reads as "redo". Neither guess is safe (one recomputes a whole sweep), so it is
// refused with the names that say each.
bool RefuseOldForce(const MakeArgs& a) {
  if (!a.old_force) return false;
  fmt::print(stderr,
             "--force: ambiguous, so refused: use --max-runs N to raise the expansion limit (what --force did), "
             "--forcerun TARGET... or --forceall to redo runs and targets that are up to date\n");
  exit_code() = kExitBadInput;
  return true;
}

// The first positional is the workflow if it names a YAML file; else the
// default workflows/paper.yaml is used and every positional is a target.
std::string SplitWorkflow(MakeArgs& a) {
  std::string workflow = "workflows/paper.yaml";
  if (!a.positional.empty()) {
    const std::string& first = a.positional.front();
    if (first.size() > 5 && (first.ends_with(".yaml") || first.ends_with(".yml"))) {
      workflow = first;
      a.positional.erase(a.positional.begin());
    }
  }
  a.options.targets = a.positional;
  return workflow;
}

void ApplySlurmOverrides(MakeArgs& a) {
  if (!a.partition.empty()) a.options.slurm_partition = a.partition;
  if (!a.account.empty()) a.options.slurm_account = a.account;
  if (!a.time.empty()) a.options.slurm_time = a.time;
  if (!a.memory.empty()) a.options.slurm_memory = a.memory;
  if (a.runs_per_task > 0) a.options.slurm_runs_per_task = a.runs_per_task;
  if (a.max_parallel > 0) a.options.slurm_max_parallel = a.max_parallel;
  a.options.backend = a.backend == "slurm" ? sweep::Backend::kSlurm : sweep::Backend::kLocal;
}

void add_common_options(CLI::App* cmd, MakeArgs& a) {
  cmd->add_option("workflow_and_targets", a.positional, "[WORKFLOW.yaml] [TARGET...] (a family file is a workflow of one)");
  cmd->add_option("--results", a.options.results_dir, "results folder (default: the workflow's results:, else results/)");
  cmd->add_option("--max-runs", a.options.command_line_max_runs,
                  "expansion limit per family, instead of the family's max_runs (at most 10^6)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1'000'000}));
  cmd->add_flag("--force", a.old_force, "refused: use --max-runs N, --forcerun TARGET... or --forceall")->group("");
  cmd->add_flag("--explain", a.options.explain,
                "say why each run or target is (not) stale (status: also the last log line of each running or "
                "stopped run)");
  cmd->add_option("--where", a.options.where,
                  "'KEY OP VALUE' (repeatable, all must hold): only runs whose run.yaml key matches, e.g. "
                  "'control.J>=1e-3' (OP ==, !=, <, <=, >, >=; text keys == and != only). make starts only "
                  "these (the rest as --no-runs treats runs not done); status counts only these")
      ->allow_extra_args(false);  // one condition per --where: a target after it stays a target
}

void register_make_command(CLI::App& app) {
  auto args = std::make_shared<MakeArgs>();
  auto* cmd = app.add_subcommand("make", "Run what is missing or stale in a workflow, then build its tables and targets");
  add_common_options(cmd, *args);
  cmd->add_option("-j,--jobs", args->options.jobs, "parallel runs, 1 to 4096 (default: the number of cores)")
      ->check(CLI::Range(1, 4096));
  cmd->add_flag("-n,--dry-run", args->options.dry_run,
                "say what would run and its CPU time (estimated from finished runs), run nothing");
  cmd->add_flag("-k,--keep-going", args->options.keep_going, "keep starting runs after one failed");
  cmd->add_option("--forcerun", args->options.forcerun,
                  "redo these targets even if up to date (a family: all its runs), and what depends on them")
      ->expected(1, -1);
  cmd->add_flag("--forceall", args->options.force_all, "redo every selected run and target even if up to date");
  cmd->add_flag("--dag", args->options.dag,
                "print the graph of families, runs, tables, fits and figures as Graphviz DOT; run nothing");
  cmd->add_option("-o,--output", args->options.dag_output, "with --dag: render to FILE.svg, .png or .pdf with dot");
  cmd->add_flag("--no-runs", args->options.no_runs,
                "start no run: write tables of the runs that are done (marked partial), then fits and figures");
  cmd->add_option("--backend", args->backend, "local or slurm")->check(CLI::IsMember({"local", "slurm"}));
  cmd->add_option("--runner", args->options.runner, "executable invoked as `RUNNER run RUN.yaml -o DIR` (default: $DST_RUNNER, else dst itself)");
  cmd->add_option("--partition", args->partition, "slurm partition");
  cmd->add_option("--account", args->account, "slurm account");
  cmd->add_option("--time", args->time, "slurm time limit per task, e.g. 01:00:00");
  cmd->add_option("--mem", args->memory, "slurm memory per task, e.g. 2G");
  cmd->add_option("--runs-per-task", args->runs_per_task, "runs bundled into one array task");
  cmd->add_option("--max-parallel", args->max_parallel, "array tasks running at once (%M)");
  cmd->callback([args] {
    if (RefuseOldForce(*args)) return;
    if (!args->options.dag_output.empty() && !args->options.dag) {
      fmt::print(stderr, "-o,--output: only with --dag\n");
      exit_code() = kExitBadInput;
      return;
    }
    std::string workflow = SplitWorkflow(*args);
    ApplySlurmOverrides(*args);
    exit_code() = sweep::Make(workflow, args->options);
  });
}

void register_status_command(CLI::App& app) {
  auto args = std::make_shared<MakeArgs>();
  auto* cmd = app.add_subcommand("status", "Show done / running / failed / missing runs per family");
  add_common_options(cmd, *args);
  cmd->callback([args] {
    if (RefuseOldForce(*args)) return;
    std::string workflow = SplitWorkflow(*args);
    exit_code() = sweep::Status(workflow, args->options);
  });
}

void register_find_command(CLI::App& app) {
  auto args = std::make_shared<MakeArgs>();
  auto* cmd = app.add_subcommand(
      "find", "List the runs (id, state, folder) whose configuration matches KEY=VALUE... (e.g. control.J=1e-3)");
  cmd->add_option("workflow_and_terms", args->positional,
                  "[WORKFLOW.yaml] section.key=value...; without a workflow, every run folder of --results")
      ->required();
  cmd->add_option("--results", args->options.results_dir, "results folder (default: the workflow's results:, else results/)");
  cmd->add_option("--max-runs", args->options.command_line_max_runs, "expansion limit per family")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1'000'000}));
  cmd->callback([args] {
    std::string workflow;
    std::vector<std::string> terms = args->positional;
    const std::string& first = terms.front();
    if (first.find('=') == std::string::npos && (first.ends_with(".yaml") || first.ends_with(".yml"))) {
      workflow = first;
      terms.erase(terms.begin());
    }
    if (terms.empty()) {
      fmt::print(stderr, "dst find: give at least one section.key=value\n");
      exit_code() = kExitBadInput;
      return;
    }
    exit_code() = sweep::Find(workflow, terms, args->options);
  });
}

void register_clean_command(CLI::App& app) {
  auto options = std::make_shared<sweep::CleanOptions>();
  auto superseded = std::make_shared<bool>(false);
  auto* cmd = app.add_subcommand("clean", "Remove run folders that no workflow refers to any more");
  cmd->add_flag("--superseded", *superseded, "run folders no workflow refers to (required: the only kind so far)")
      ->required();
  cmd->add_option("workflows", options->workflows, "the workflows whose runs are kept (default: workflows/*.yaml)");
  cmd->add_option("--results", options->results_dir, "results folder to clean (default: each folder the workflows declare with results:, else results/)");
  cmd->add_flag("-n,--dry-run", options->dry_run, "list what would be removed, remove nothing");
  cmd->add_flag("--include-committed", options->include_committed,
                "also remove folders holding git-tracked files (committed records)");
  cmd->add_option("--max-runs", options->limits.command_line_max_runs, "expansion limit per family")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1'000'000}));
  // The callback owns the flag's storage too: CLI11 writes it while parsing, after
  // this function has returned (ASan caught the use after free).
  cmd->callback([options, superseded] { exit_code() = sweep::CleanSuperseded(*options); });
}

void register_sweep_task_command(CLI::App& app) {
  auto manifest = std::make_shared<std::string>();
  auto task = std::make_shared<int>(-1);
  auto* cmd = app.add_subcommand("sweep-task", "Run the runs of one Slurm array task (used by job scripts)");
  cmd->group("");  // internal: hidden from --help
  cmd->add_option("manifest", *manifest, "manifest.json of the submission")->required();
  cmd->add_option("task_id", *task, "array task id (default: $SLURM_ARRAY_TASK_ID)");
  cmd->callback([manifest, task] { exit_code() = sweep::RunSlurmTask(*manifest, *task); });
}

}  // namespace

void register_sweep_commands(CLI::App& app) {
  register_check_command(app);
  register_make_command(app);
  register_status_command(app);
  register_find_command(app);
  register_clean_command(app);
  register_sweep_task_command(app);
}

}  // namespace dst::app
