#include "dst/sweep/make.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dst/sweep/executor.hpp"
#include "dst/sweep/files.hpp"
#include "dst/sweep/record.hpp"
#include "dst/sweep/slurm.hpp"
#include "dst/sweep/table.hpp"
#include "dst/sweep/target_step.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;

namespace {

struct Plan {
  std::vector<RunTask> to_run;  // with the reason each must run
  std::size_t up_to_date = 0;
  std::size_t total_runs = 0;
};

// Every distinct run of the selected families, labelled with every family of the
// workflow that contains it: a run shared with a family not asked for this time
// (e.g. seed-2 halves tabled under two names) still belongs to that family too.
std::vector<RunTask> CollectRuns(const Workflow& workflow, const std::vector<const Target*>& targets) {
  std::map<std::string, std::vector<std::string>> families_of;
  for (const Target& t : workflow.targets) {
    if (t.kind != TargetKind::kFamily) continue;
    for (const PlannedRun& run : t.family->runs) {
      std::vector<std::string>& names = families_of[run.id];
      if (names.empty() || names.back() != t.family->name) names.push_back(t.family->name);
    }
  }
  std::vector<RunTask> runs;
  std::set<std::string> seen;
  for (const Target* t : targets) {
    if (t->kind != TargetKind::kFamily) continue;
    for (const PlannedRun& run : t->family->runs) {
      if (seen.insert(run.id).second) runs.push_back({run, families_of.at(run.id), ""});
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
  for (std::size_t i = 0; i < runs.size(); ++i) {
    status[i] = InspectRun(results_dir, runs[i].run.id);
    if (status[i].state != RunState::kDone) {
      needed[i] = true;
      runs[i].reason = status[i].reason;
    }
  }
  // A run that must execute needs its warm-start source's run.h5; a source whose
  // record is valid but whose run.h5 is gone (a fresh clone) runs again.
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const std::string& source = runs[i].run.warm_start_from_id;
      if (!needed[i] || source.empty() || !by_id.count(source)) continue;
      std::size_t s = by_id[source];
      if (!needed[s] && !fs::exists(PathsFor(results_dir, source).run_h5)) {
        needed[s] = true;
        runs[s].reason = fmt::format("its run.h5 is needed to warm-start {}", runs[i].run.id);
        changed = true;
      }
    }
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (needed[i]) {
      plan.to_run.push_back(runs[i]);
    } else {
      ++plan.up_to_date;
    }
  }
  return plan;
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

// The workflow and the targets named on the command line (all when none), or
// false after printing the configuration error (file:line:col: key: message).
bool LoadSelected(const std::string& workflow_path, const MakeOptions& options, Workflow* workflow,
                  std::vector<const Target*>* targets) {
  try {
    ExpansionLimits limits{options.max_runs, options.force};
    *workflow = LoadWorkflow(workflow_path, limits);
    *targets = SelectTargets(*workflow, options.targets);
  } catch (const ConfigError& e) {
    fmt::print(stderr, "{}\n", e.what());
    return false;
  }
  return true;
}

}  // namespace

int Make(const std::string& workflow_path, const MakeOptions& options) {
  // Load and expand everything first: bad input stops here, before results/ is touched.
  Workflow workflow;
  std::vector<const Target*> targets;
  if (!LoadSelected(workflow_path, options, &workflow, &targets)) return 2;
  const std::string& results = options.results_dir;
  Plan plan = MakePlan(results, CollectRuns(workflow, targets));

  if (options.dry_run || options.explain) {
    fmt::print("{}: {} run(s) in {} target(s); {} up to date, {} to run\n", workflow.name, plan.total_runs,
               targets.size(), plan.up_to_date, plan.to_run.size());
    for (const RunTask& task : plan.to_run) {
      const char* verb = options.no_runs ? "not done (--no-runs: left out)" : options.dry_run ? "would run" : "run";
      fmt::print("{} {} ({} {}){}\n", verb, task.run.id, fmt::join(task.families, ","),
                 task.run.label, options.explain ? ": " + task.reason : "");
    }
    if (options.explain && plan.to_run.empty()) fmt::print("every run has a valid record.json\n");
    // A target downstream of a family with runs to do will change too.
    std::set<std::string> changing;
    std::set<std::string> ids_to_run;
    for (const RunTask& task : plan.to_run) ids_to_run.insert(task.run.id);
    for (const Target* t : targets) {
      if (t->kind == TargetKind::kFamily) {
        for (const PlannedRun& run : t->family->runs) {
          if (ids_to_run.count(run.id)) changing.insert(t->name);
        }
        continue;
      }
      TargetStaleness s = TargetIsStale(results, workflow, *t);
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
    if (options.dry_run) return 0;
  }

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
  } else if (!options.explain) {
    fmt::print("{}: all {} run(s) up to date\n", workflow.name, plan.total_runs);
  }

  bool all_ok = true;
  std::set<std::string> built;
  for (const Target* t : targets) {
    if (t->kind == TargetKind::kFamily) {
      if (!FamilyComplete(results, *t->family) && options.no_runs) {
        const std::string path = FamilyTablePath(results, *t->family);
        if (const int older = OlderPhysicsVersionOfTable(results, path); older != 0) {
          // Nothing already computed is lost: the table stays the older version's
          // until its runs are re-run at this one (then a full make rebuilds it).
          fmt::print("kept {}: it holds runs of physics version {}, this dst is version {}; a table of the "
                     "runs done at version {} would drop them (re-run the family to rebuild it)\n",
                     path, older, dst::kPhysicsVersion, dst::kPhysicsVersion);
          built.insert(t->name);
          continue;
        }
        if (UpdateFileAtomically(path, BuildFamilyTable(results, *t->family, /*only_done=*/true)))
          fmt::print("wrote {} (partial: only the runs that are done)\n", path);
        built.insert(t->name);
        continue;
      }
      if (!FamilyComplete(results, *t->family)) {
        fmt::print("target {}: incomplete, table not written\n", t->name);
        all_ok = false;
        continue;
      }
      const std::string path = FamilyTablePath(results, *t->family);
      if (UpdateFileAtomically(path, BuildFamilyTable(results, *t->family))) fmt::print("wrote {}\n", path);
      built.insert(t->name);
      continue;
    }
    bool inputs_ready = true;
    for (const std::string& dep : t->depends) inputs_ready = inputs_ready && built.count(dep);
    if (!inputs_ready) {
      fmt::print("target {}: skipped, an input is not built\n", t->name);
      all_ok = false;
      continue;
    }
    TargetStaleness s = TargetIsStale(results, workflow, *t);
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
  return all_ok ? 0 : 1;
}

int Status(const std::string& workflow_path, const MakeOptions& options) {
  Workflow workflow;
  std::vector<const Target*> targets;
  if (!LoadSelected(workflow_path, options, &workflow, &targets)) return 2;
  PrintSlurmStatus(options.results_dir, workflow);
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
    std::map<RunState, int> counts;
    for (const PlannedRun& run : t->family->runs) ++counts[InspectRun(options.results_dir, run.id).state];
    int missing = counts[RunState::kMissing] + counts[RunState::kInvalid];
    fmt::print("{:<{}} {:>5} {:>5} {:>8} {:>7} {:>8} {:>8}\n", t->family->name, family_width,
               t->family->runs.size(), counts[RunState::kDone], counts[RunState::kRunning],
               counts[RunState::kFailed], counts[RunState::kPartial], missing);
    complete = complete && counts[RunState::kDone] == static_cast<int>(t->family->runs.size());
    if (options.explain) {
      for (const PlannedRun& run : t->family->runs) {
        RunStatus s = InspectRun(options.results_dir, run.id);
        fmt::print("  {} {:<8} {} — {}\n", run.id, ToString(s.state), run.label, s.reason);
      }
    }
  }
  for (const Target* t : targets) {
    if (t->kind == TargetKind::kFamily) continue;
    TargetStaleness s = TargetIsStale(options.results_dir, workflow, *t);
    fmt::print("target {:<{}} {}\n", t->name, target_width, s.stale ? "stale: " + s.reason : "up to date");
  }
  return complete ? 0 : 1;
}

}  // namespace dst::sweep
