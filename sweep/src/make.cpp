#include "dst/sweep/make.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "continuation.hpp"
#include "cost_estimate.hpp"
#include "dag.hpp"
#include "warm_start_inputs.hpp"
#include "dst/sweep/executor.hpp"
#include "explain.hpp"
#include "dst/sweep/files.hpp"
#include "dst/sweep/record.hpp"
#include "dst/sweep/slurm.hpp"
#include "table.hpp"
#include "target_step.hpp"
#include "identity.hpp"
#include "run_filter.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;

namespace {

struct Plan {
  std::vector<RunTask> to_run;  // with the reason each must run
  std::size_t up_to_date = 0;
  std::size_t total_runs = 0;
  // --where: the conditions as given ("" without), how many runs they select, and
  // the runs that would run but are left out (with the reason), which a make
  // treats as --no-runs treats runs that are not done.
  std::string where;
  std::size_t selected = 0;
  std::vector<RunTask> left_out;
  std::set<std::string> left_out_ids;
  // Done runs of warm-starting families that have their run.h5 but no intact
  // end_state.h5: a make (not -n) writes it from run.h5 (WriteMissingEndStates).
  std::vector<PlannedRun> without_end_state;
};

// Every distinct run of the selected families, labelled with every family of the
// workflow that contains it: a run shared with a family not asked for this time
// (e.g. seed-2 halves tabled under two names) still belongs to that family too.
// forced: target name -> why it is forced ("--forceall", "--forcerun NAME").
std::vector<RunTask> CollectRuns(const Workflow& workflow, const std::vector<const Target*>& targets,
                                 const std::map<std::string, std::string>& forced) {
  std::map<std::string, std::vector<std::string>> families_of;
  std::set<std::string> in_warm_start_family;  // of any family of the workflow, asked for or not
  for (const Target& t : workflow.targets) {
    if (t.kind != TargetKind::kFamily) continue;
    for (const PlannedRun& run : t.family->runs) {
      std::vector<std::string>& names = families_of[run.id];
      if (names.empty() || names.back() != t.family->name) names.push_back(t.family->name);
      if (t.family->warm_start != WarmStart::kNone) in_warm_start_family.insert(run.id);
    }
  }
  std::vector<RunTask> runs;
  std::set<std::string> seen;
  for (const Target* t : targets) {
    if (t->kind != TargetKind::kFamily) continue;
    auto why = forced.find(t->name);
    for (const PlannedRun& run : t->family->runs) {
      if (seen.insert(run.id).second)
        runs.push_back({run, families_of.at(run.id), "", /*forced=*/false, in_warm_start_family.count(run.id) > 0});
      if (why == forced.end()) continue;
      // A run two families share is forced when either is.
      auto it = std::find_if(runs.begin(), runs.end(), [&](const RunTask& r) { return r.run.id == run.id; });
      it->forced = true;
      it->reason = "forced (" + why->second + ")";
    }
  }
  return runs;
}

Plan MakePlan(const std::string& results_dir, std::vector<RunTask> runs) {
  Plan plan;
  plan.total_runs = runs.size();
  std::map<std::string, std::size_t> by_id;
  for (std::size_t i = 0; i < runs.size(); ++i) by_id[runs[i].run.id] = i;
  std::vector<bool> needed(runs.size(), false);
  std::vector<RunStatus> status(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) status[i] = InspectRun(results_dir, runs[i].run.id);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (status[i].state != RunState::kDone) {
      needed[i] = true;
      runs[i].reason = status[i].reason;
    } else if (runs[i].forced) {
      needed[i] = true;  // the reason was set when it was forced
    } else if (const std::string& source = runs[i].run.warm_start_from_id; !source.empty() && by_id.count(source)) {
      const std::string why = WarmStartSourceProblem(results_dir, runs[i].run.id, source, status[by_id[source]]);
      if (!why.empty()) {
        needed[i] = true;
        runs[i].reason = why;
      }
    }
  }
  // A run that must execute needs its warm-start source's run.h5 or end_state.h5;
  // a source whose record is valid but that has neither (a fresh clone of a folder
  // that did not commit end states) runs again. And a run whose source runs again
  // is stale too: it started from the old state.
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const std::string& source = runs[i].run.warm_start_from_id;
      if (source.empty() || !by_id.count(source)) continue;
      std::size_t s = by_id[source];
      if (needed[i] && !needed[s]) {
        if (const WarmStartInput input = FindWarmStartInput(results_dir, source); input.path.empty()) {
          needed[s] = true;
          runs[s].reason = fmt::format("{}; one is needed to warm-start {}", input.problem, runs[i].run.id);
          changed = true;
        }
      }
      if (needed[s] && !needed[i]) {
        needed[i] = true;
        runs[i].reason = fmt::format("its warm-start source {} runs again", source);
        changed = true;
      }
    }
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (needed[i]) {
      // A run that is done runs as a forced attempt beside its record, which it
      // replaces only once it succeeded.
      runs[i].forced = status[i].state == RunState::kDone;
      plan.to_run.push_back(runs[i]);
    } else {
      ++plan.up_to_date;
      if (runs[i].in_warm_start_family && LacksEndState(results_dir, runs[i].run.id))
        plan.without_end_state.push_back(runs[i].run);
    }
  }
  return plan;
}

// The plan with the filter applied: the one place runs are selected, before
// either backend (or -n, --explain, --dag) sees them.
Plan MakeSelectedPlan(const std::string& results_dir, std::vector<RunTask> runs, const RunFilter& filter) {
  const std::size_t selected = static_cast<std::size_t>(std::count_if(
      runs.begin(), runs.end(), [&](const RunTask& task) { return filter.Matches(task.run.resolved.config); }));
  Plan plan = MakePlan(results_dir, std::move(runs));
  if (filter.empty()) return plan;
  plan.where = filter.Describe();
  plan.selected = selected;
  FilteredRuns split = SplitBySelection(std::move(plan.to_run), filter);
  plan.to_run = std::move(split.selected);
  plan.left_out = std::move(split.left_out);
  for (const RunTask& task : plan.left_out) plan.left_out_ids.insert(task.run.id);
  return plan;
}

// Whether --where left out a run of this family that would have run.
bool LeavesOutRunOf(const Plan& plan, const Family& family) {
  if (plan.left_out_ids.empty()) return false;
  return std::any_of(family.runs.begin(), family.runs.end(),
                     [&](const PlannedRun& run) { return plan.left_out_ids.count(run.id) > 0; });
}

// --where: how many runs it selects, and how many that would run it leaves out.
void PrintSelection(const Workflow& workflow, const Plan& plan) {
  if (plan.where.empty()) return;
  fmt::print("{}: {} selects {} of {} run(s); {} run(s) to do left out (not started)\n", workflow.name, plan.where,
             plan.selected, plan.total_runs, plan.left_out.size());
}

// The conditions of --where, or nullopt after printing why they are bad.
std::optional<RunFilter> ParseWhere(const MakeOptions& options) {
  try {
    return RunFilter::Parse(options.where);
  } catch (const ConfigError& e) {
    fmt::print(stderr, "{}\n", e.what());
    return std::nullopt;
  }
}

SlurmOptions EffectiveSlurm(const Workflow& w, const MakeOptions& o) {
  SlurmOptions s = w.slurm;
  if (o.slurm_partition) s.partition = *o.slurm_partition;
  if (o.slurm_account) s.account = *o.slurm_account;
  if (o.slurm_time) s.time = *o.slurm_time;
  if (o.slurm_memory) s.memory = *o.slurm_memory;
  if (o.slurm_runs_per_task) s.runs_per_task = *o.slurm_runs_per_task;
  if (o.slurm_max_parallel) s.max_parallel = *o.slurm_max_parallel;
  return s;
}

bool FamilyComplete(const std::string& results_dir, const Family& family) {
  for (const PlannedRun& run : family.runs) {
    if (InspectRun(results_dir, run.id).state != RunState::kDone) return false;
  }
  return true;
}

// Loading checked every output's path below ./results; the folder used (--results,
// or the workflow's results:) is checked here, before anything runs: its longest
// file is a run's set-aside checkpoint (engine/src/checkpoint.cpp), and a target's
// output may be longer.
bool ResultsFolderFits(const Workflow& workflow, const ResultsFolder& results) {
  std::vector<std::string> relative = {"runs/0123456789abcdef/checkpoint.h5.corrupt-20261223T193000Z-99"};
  for (const Target& t : workflow.targets) relative.push_back(TargetOutput(t));
  for (const std::string& path : relative) {
    if (auto problem = ResultsPathProblem(path, results.path)) {
      const std::string where = results.origin == "--results" ? "--results"
                                : workflow.results_dir.empty()
                                    ? "results folder"
                                    : fmt::format("{}:{}:{}: results", workflow.results_where.file,
                                                  workflow.results_where.line, workflow.results_where.column);
      fmt::print(stderr, "{}: {} {}\n", where,
                 path.rfind("runs/", 0) == 0 ? "a run's longest file (runs/<id>/checkpoint.h5.corrupt-<time>)" : "the output " + path, *problem);
      return false;
    }
  }
  return true;
}

// The workflow and the targets named on the command line (all when none), or
// false after printing the configuration error (file:line:col: key: message).
bool LoadSelected(const std::string& workflow_path, const MakeOptions& options, Workflow* workflow,
                  std::vector<const Target*>* targets) {
  try {
    ExpansionLimits limits{options.max_runs, options.command_line_max_runs};
    *workflow = LoadWorkflow(workflow_path, limits);
    // A --forcerun target is built even when it is not among the targets asked for.
    std::vector<std::string> names = options.targets;
    if (!options.forcerun.empty()) {
      if (names.empty()) {
        for (const Target* t : SelectTargets(*workflow, {})) names.push_back(t->name);
      }
      names.insert(names.end(), options.forcerun.begin(), options.forcerun.end());
      SelectTargets(*workflow, options.forcerun);  // an unknown name is an error, with a suggestion
    }
    *targets = SelectTargets(*workflow, names);
  } catch (const ConfigError& e) {
    fmt::print(stderr, "{}\n", e.what());
    return false;
  }
  return ResultsFolderFits(*workflow, ChooseResultsFolder(*workflow, options.results_dir));
}

// The one line -n, --explain and dst status print first: which folder is read and written.
void PrintResultsFolder(const ResultsFolder& results) {
  fmt::print("results folder: {} ({})\n", results.path, results.origin);
}

// Target name -> why it is forced: every selected target with --forceall, else
// the --forcerun targets and everything downstream of them (their inputs change).
std::map<std::string, std::string> ForcedTargets(const std::vector<const Target*>& targets, const MakeOptions& options) {
  std::map<std::string, std::string> forced;
  for (const Target* t : targets) {
    if (options.force_all) {
      forced[t->name] = "--forceall";
      continue;
    }
    if (std::find(options.forcerun.begin(), options.forcerun.end(), t->name) != options.forcerun.end()) {
      forced[t->name] = "--forcerun " + t->name;
      continue;
    }
    for (const std::string& dep : t->depends) {
      if (forced.count(dep)) {
        forced[t->name] = fmt::format("its input {} is forced", dep);
        break;
      }
    }
  }
  return forced;
}

TargetStaleness Staleness(const std::string& results, const Workflow& workflow, const Target& t,
                          const std::map<std::string, std::string>& forced) {
  if (auto it = forced.find(t.name); it != forced.end()) return {true, "forced (" + it->second + ")"};
  return TargetIsStale(results, workflow, t);
}

}  // namespace

namespace {

// Whether `dst make --no-runs` would rewrite this family's table (BuildTargets):
// not when it keeps a table of an older physics version, else when the table of the
// runs that are done differs from the files on disk. An unreadable record counts as
// a change (the make would report it).
bool NoRunsTableWouldChange(const std::string& results, const Family& family) {
  const std::string path = FamilyTablePath(results, family);
  if (!FamilyComplete(results, family) && OlderPhysicsVersionOfTable(results, path) != 0) return false;
  try {
    const FamilyTable table = BuildFamilyTable(results, family, /*only_done=*/!FamilyComplete(results, family));
    return ReadFileText(path).value_or("") != table.csv ||
           ReadFileText(TableMetadataPath(path)).value_or("") != table.metadata;
  } catch (const std::exception&) {
    return true;
  }
}

// What the runs to do will cost, estimated from the finished runs (one line, and
// the estimates for --explain); nothing when no run is to start (--no-runs).
std::vector<RunCostEstimate> PrintCostOfRunsToDo(const std::string& results, const Workflow& workflow,
                                                 const Plan& plan, const MakeOptions& options) {
  if (options.no_runs || plan.to_run.empty()) return {};
  std::vector<RunCostEstimate> costs = EstimateRunCosts(results, plan.to_run);
  fmt::print("{}: {}\n", workflow.name, DescribeTotalCost(costs));
  return costs;
}

// --dry-run / --explain: what would run and why, and which targets would be built.
void PrintPlan(const std::string& results, const Workflow& workflow, const std::vector<const Target*>& targets,
               const Plan& plan, const std::map<std::string, std::string>& forced, const MakeOptions& options) {
  fmt::print("{}: {} run(s) in {} target(s); {} up to date, {} to run\n", workflow.name, plan.total_runs,
             targets.size(), plan.up_to_date, plan.to_run.size());
  const std::vector<RunCostEstimate> costs = PrintCostOfRunsToDo(results, workflow, plan, options);
  PrintSelection(workflow, plan);
  // A run never run before may replace a stored record its configuration differs from.
  std::map<std::string, std::string> changes;
  if (options.explain) {
    std::set<std::string> current_ids;
    for (const Target& t : workflow.targets) {
      if (t.kind != TargetKind::kFamily) continue;
      for (const PlannedRun& run : t.family->runs) current_ids.insert(run.id);
    }
    std::vector<RunTask> new_runs;
    for (const RunTask& task : plan.to_run) {
      if (InspectRun(results, task.run.id).state == RunState::kMissing && !task.forced) new_runs.push_back(task);
    }
    changes = ExplainNewRuns(results, current_ids, new_runs);
  }
  for (std::size_t i = 0; i < plan.to_run.size(); ++i) {
    const RunTask& task = plan.to_run[i];
    const char* verb = options.no_runs ? "not done (--no-runs: left out)" : options.dry_run ? "would run" : "run";
    std::string why = options.explain ? ": " + task.reason : "";
    if (auto it = changes.find(task.run.id); it != changes.end()) why += "; " + it->second;
    if (options.explain)
      if (const std::string from = PlannedContinuation(results, task); !from.empty()) why += "; goes on from " + from;
    if (options.explain) why += EndStateStartNote(results, task, plan.to_run);
    if (options.explain && !costs.empty()) why += "; " + DescribeRunCost(costs[i]);
    fmt::print("{} {} ({} {}){}\n", verb, task.run.id, fmt::join(task.families, ","), task.run.label, why);
  }
  if (options.explain) {
    for (const RunTask& task : plan.left_out)
      fmt::print("left out {} ({} {}): {}\n", task.run.id, fmt::join(task.families, ","), task.run.label,
                 task.reason);
  }
  if (options.explain && plan.to_run.empty() && plan.left_out.empty()) fmt::print("every run has a valid record.json\n");
  // A target downstream of a family with runs to do will change too.
  std::set<std::string> changing;
  std::set<std::string> ids_to_run;
  for (const RunTask& task : plan.to_run) ids_to_run.insert(task.run.id);
  for (const Target* t : targets) {
    if (t->kind == TargetKind::kFamily) {
      const std::vector<PlannedRun>& runs = t->family->runs;
      const bool runs_change_it = !options.no_runs && std::any_of(runs.begin(), runs.end(), [&](const PlannedRun& run) {
        return ids_to_run.count(run.id) > 0;
      });
      // Under --no-runs (and for the runs --where leaves out) the runs left out change
      // nothing: the family changes only if the table BuildTargets would write
      // differs from the one on disk.
      if (runs_change_it || ((options.no_runs || LeavesOutRunOf(plan, *t->family)) &&
                             NoRunsTableWouldChange(results, *t->family)))
        changing.insert(t->name);
      continue;
    }
    TargetStaleness s = Staleness(results, workflow, *t, forced);
    for (const std::string& dep : t->depends) {
      if (!s.stale && changing.count(dep)) s = {true, fmt::format("its input {} will change", dep)};
    }
    if (s.stale) changing.insert(t->name);
    if (s.stale) {
      fmt::print("{} target {}{}\n", options.dry_run ? "would build" : "build", t->name,
                 options.explain ? ": " + s.reason : "");
    } else if (options.explain) {
      fmt::print("target {} is up to date\n", t->name);
    }
  }
}

// Runs what the plan lists (locally, or submits it to Slurm). Returns the exit code
// when the make ends here (interrupted, or submitted), else nullopt; *runs_failed
// tells whether a run failed.
std::optional<int> RunPlanned(const std::string& results, const Workflow& workflow, const Plan& plan,
                              const MakeOptions& options, bool* runs_failed) {
  if (!plan.to_run.empty() && options.no_runs) {
    fmt::print("{}: {} run(s) not done; --no-runs: building from the {} that are\n", workflow.name,
               plan.to_run.size(), plan.up_to_date);
  } else if (!plan.to_run.empty()) {
    if (options.backend == Backend::kSlurm) {
      return SubmitToSlurm(results, workflow, plan.to_run, EffectiveSlurm(workflow, options),
                           options.runner.empty() ? DefaultRunner() : options.runner);
    }
    LocalOptions local{results, options.runner, options.jobs, options.keep_going};
    ExecutionReport report = ExecuteLocally(plan.to_run, local);
    fmt::print("runs: {} done, {} failed, {} skipped{}\n", report.done, report.failed, report.skipped,
               report.interrupted ? " (interrupted: rerun dst make to resume)" : "");
    if (report.interrupted) return 1;
    // A forced run that failed leaves its family complete (the old record stands),
    // but the make still failed.
    *runs_failed = report.failed > 0;
  } else if (!plan.left_out.empty()) {
    fmt::print("{}: nothing selected to run; building from the {} run(s) that are done\n", workflow.name,
               plan.up_to_date);
  } else if (!options.explain) {
    fmt::print("{}: all {} run(s) up to date\n", workflow.name, plan.total_runs);
  }
  return std::nullopt;
}

// Writes a family's table and says whether it was built: the whole table once every
// run is done; else, if partial_allowed (--no-runs, or --where left some of its runs
// out), a table of the runs that are done, marked partial; else nothing.
bool BuildFamilyTarget(const std::string& results, const Target& target, bool partial_allowed) {
  const Family& family = *target.family;
  const std::string path = FamilyTablePath(results, family);
  if (FamilyComplete(results, family)) {
    if (WriteFamilyTable(path, BuildFamilyTable(results, family))) fmt::print("wrote {}\n", path);
    return true;
  }
  if (!partial_allowed) {
    fmt::print("target {}: incomplete, table not written\n", target.name);
    return false;
  }
  if (const int older = OlderPhysicsVersionOfTable(results, path); older != 0) {
    // Nothing already computed is lost: the table stays the older version's
    // until its runs are re-run at this one (then a full make rebuilds it).
    fmt::print("kept {}: it holds runs of physics version {}, this dst is version {}; a table of the "
               "runs done at version {} would drop them (re-run the family to rebuild it)\n",
               path, older, dst::kPhysicsVersion, dst::kPhysicsVersion);
    // Kept, but readable as plain CSV: the layout moves, the rows do not.
    if (const auto converted = KeptTableInCurrentLayout(path, family.name, older);
        converted && WriteFamilyTable(path, *converted))
      fmt::print("rewrote {} header-first with its table.json (the same rows)\n", path);
    return true;
  }
  if (WriteFamilyTable(path, BuildFamilyTable(results, family, /*only_done=*/true)))
    fmt::print("wrote {} (partial: only the runs that are done)\n", path);
  return true;
}

// Writes the tables of the selected families and builds the stale targets in order.
bool BuildTargets(const std::string& results, const Workflow& workflow, const std::vector<const Target*>& targets,
                  const std::map<std::string, std::string>& forced, const MakeOptions& options, const Plan& plan) {
  bool all_ok = true;
  std::set<std::string> built;
  for (const Target* t : targets) {
    if (t->kind == TargetKind::kFamily) {
      if (BuildFamilyTarget(results, *t, options.no_runs || LeavesOutRunOf(plan, *t->family)))
        built.insert(t->name);
      else
        all_ok = false;
      continue;
    }
    bool inputs_ready = true;
    for (const std::string& dep : t->depends) inputs_ready = inputs_ready && built.count(dep);
    if (!inputs_ready) {
      fmt::print("target {}: skipped, an input is not built\n", t->name);
      all_ok = false;
      continue;
    }
    TargetStaleness s = Staleness(results, workflow, *t, forced);
    if (s.stale) {
      std::string why;
      if (!BuildTarget(results, workflow, *t, &why)) {
        fmt::print("target {}: FAILED: {}\n", t->name, why);
        all_ok = false;
        if (!options.keep_going) break;
        continue;
      }
      fmt::print("built target {}\n", t->name);
    }
    built.insert(t->name);
  }
  return all_ok;
}

}  // namespace

ResultsFolder ChooseResultsFolder(const Workflow& workflow, const std::string& command_line_results) {
  if (!command_line_results.empty()) return {command_line_results, "--results"};
  if (!workflow.results_dir.empty()) {
    const SourceLocation& at = workflow.results_where;
    return {workflow.results_dir, fmt::format("results: in {}:{}:{}", at.file, at.line, at.column)};
  }
  return {"results", "default"};
}

int Make(const std::string& workflow_path, const MakeOptions& options) {
  // Load and expand everything first: bad input stops here, before results/ is touched.
  const std::optional<RunFilter> filter = ParseWhere(options);
  if (!filter) return 2;
  Workflow workflow;
  std::vector<const Target*> targets;
  if (!LoadSelected(workflow_path, options, &workflow, &targets)) return 2;
  const ResultsFolder folder = ChooseResultsFolder(workflow, options.results_dir);
  const std::string& results = folder.path;
  const std::map<std::string, std::string> forced = ForcedTargets(targets, options);
  // --no-runs starts no run, forced or not.
  Plan plan = MakeSelectedPlan(
      results, CollectRuns(workflow, targets, options.no_runs ? decltype(forced){} : forced), *filter);
  if (options.dag) {
    std::set<std::string> ids_to_run;
    for (const RunTask& task : plan.to_run) ids_to_run.insert(task.run.id);
    return PrintDag(results, workflow, targets, ids_to_run, options.dag_output);
  }
  if (options.dry_run || options.explain) {
    PrintResultsFolder(folder);
    PrintPlan(results, workflow, targets, plan, forced, options);
    if (!plan.without_end_state.empty())
      fmt::print("{}\n", DescribeEndStatesToWrite(plan.without_end_state, options.dry_run, options.explain));
    if (options.dry_run) return 0;
  } else {
    PrintCostOfRunsToDo(results, workflow, plan, options);
    PrintSelection(workflow, plan);
  }
  WriteMissingEndStates(results, plan.without_end_state);
  bool runs_failed = false;
  if (auto code = RunPlanned(results, workflow, plan, options, &runs_failed)) return *code;
  // A forced run that failed leaves its family complete (the old record stands),
  // but the make still failed.
  const bool targets_ok = BuildTargets(results, workflow, targets, forced, options, plan);
  return targets_ok && !runs_failed ? 0 : 1;
}

int Status(const std::string& workflow_path, const MakeOptions& options) {
  const std::optional<RunFilter> filter = ParseWhere(options);
  if (!filter) return 2;
  Workflow workflow;
  std::vector<const Target*> targets;
  if (!LoadSelected(workflow_path, options, &workflow, &targets)) return 2;
  const ResultsFolder folder = ChooseResultsFolder(workflow, options.results_dir);
  const std::string& results = folder.path;
  PrintResultsFolder(folder);
  if (!filter->empty()) fmt::print("{}: counting only the runs it selects\n", filter->Describe());
  PrintSlurmStatus(results, workflow);
  // The name columns are 24 and 17 wide or as wide as the longest name, so long names
  // keep the columns aligned.
  std::size_t family_width = 24, target_width = 17;
  for (const Target* t : targets) {
    if (t->kind == TargetKind::kFamily)
      family_width = std::max(family_width, t->family->name.size());
    else
      target_width = std::max(target_width, t->name.size());
  }
  fmt::print("{:<{}} {:>5} {:>5} {:>8} {:>7} {:>8} {:>8}\n", "family", family_width, "runs", "done", "running",
             "failed", "partial", "missing");
  bool complete = true;
  for (const Target* t : targets) {
    if (t->kind != TargetKind::kFamily) continue;
    std::vector<const PlannedRun*> runs;  // the runs --where selects: all without it
    for (const PlannedRun& run : t->family->runs) {
      if (filter->Matches(run.resolved.config)) runs.push_back(&run);
    }
    std::map<RunState, int> counts;
    for (const PlannedRun* run : runs) ++counts[InspectRun(results, run->id).state];
    int missing = counts[RunState::kMissing] + counts[RunState::kInvalid];
    fmt::print("{:<{}} {:>5} {:>5} {:>8} {:>7} {:>8} {:>8}\n", t->family->name, family_width, runs.size(),
               counts[RunState::kDone], counts[RunState::kRunning], counts[RunState::kFailed],
               counts[RunState::kPartial], missing);
    complete = complete && counts[RunState::kDone] == static_cast<int>(runs.size());
    // Done runs that stopped at run.strain short of their error target.
    std::map<std::string, std::string> warnings;
    for (const PlannedRun* run : runs) {
      if (std::string w = RecordTargetErrorWarning(results, run->id); !w.empty()) warnings[run->id] = w;
    }
    if (options.explain) {
      for (const PlannedRun* run : runs) {
        RunStatus s = InspectRun(results, run->id);
        auto w = warnings.find(run->id);
        // How far a running run has come, or where a stopped one will go on from:
        // its engine's last progress line.
        std::string progress;
        if (s.state == RunState::kRunning || s.state == RunState::kPartial) {
          if (std::string line = LastLogLine(PathsFor(results, run->id).log); !line.empty())
            progress = "; last log line: " + line;
        }
        fmt::print("  {} {:<8} {} — {}{}{}\n", run->id, ToString(s.state), run->label, s.reason, progress,
                   w == warnings.end() ? "" : "; warning: " + w->second);
      }
    }
    if (!warnings.empty()) {
      fmt::print("  warning: {} run(s) of {} missed run.target_rel_error (e.g. {}: {}){}\n", warnings.size(),
                 t->family->name, warnings.begin()->first, warnings.begin()->second,
                 options.explain ? "" : "; --explain lists them");
    }
  }
  for (const Target* t : targets) {
    if (t->kind == TargetKind::kFamily) continue;
    TargetStaleness s = TargetIsStale(results, workflow, *t);
    fmt::print("target {:<{}} {}\n", t->name, target_width, s.stale ? "stale: " + s.reason : "up to date");
  }
  return complete ? 0 : 1;
}

}  // namespace dst::sweep
