// `dst make` and `dst status`: build only stale targets of a workflow.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dst/sweep/workflow.hpp"

namespace dst::sweep {

enum class Backend { kLocal, kSlurm };

struct MakeOptions {
  std::string results_dir;            // --results DIR; empty: the workflow's `results:`, else results/
  std::vector<std::string> targets;  // empty: the workflow's default targets
  int jobs = 0;                      // 0: the number of cores
  bool dry_run = false;
  bool explain = false;
  bool keep_going = false;
  std::vector<std::string> forcerun; // --forcerun: these targets (their runs, or their build) redone
  bool force_all = false;            // --forceall: every selected run and target redone
  bool no_runs = false;              // start no run: tables of what is done, then fits and figures
  // --where 'KEY OP VALUE': start only the runs every condition selects (the others
  // as --no-runs treats runs not done); dst status counts only the selected runs.
  std::vector<std::string> where;
  std::size_t max_runs = 1000;
  std::size_t command_line_max_runs = 0;  // --max-runs N (0: the family's max_runs, else max_runs)
  bool dag = false;                  // --dag: print the graph as Graphviz DOT, run nothing
  std::string dag_output;            // --dag -o FILE.svg|png|pdf: render it with `dot`
  Backend backend = Backend::kLocal;
  std::string runner;                // empty: DST_RUNNER, else this binary
  SlurmOptions slurm;                // workflow values, overridden from the command line
  std::optional<std::string> slurm_partition, slurm_account, slurm_time, slurm_memory;
  std::optional<int> slurm_runs_per_task, slurm_max_parallel;
};

// The results folder a command works in and why: --results DIR, else the
// workflow's `results: DIR`, else results/ (each relative to the current directory).
struct ResultsFolder {
  std::string path;
  std::string origin;  // "--results", "results: in FILE:LINE:COL" or "default"
};
ResultsFolder ChooseResultsFolder(const Workflow& workflow, const std::string& command_line_results);

// Exit codes: 0 everything built (or nothing to do), 1 something failed,
// 2 bad input (nothing was started and results/ was not touched).
int Make(const std::string& workflow_path, const MakeOptions& options);

int Status(const std::string& workflow_path, const MakeOptions& options);

}  // namespace dst::sweep
