// Executing runs: preparing a run's folder, starting `dst run` (or a fake runner
// in tests), and turning its exit code and summary.json into a record. The local
// backend runs a pool of such processes; Slurm tasks run the same steps.
#pragma once

#include <string>
#include <vector>

#include "dst/sweep/family.hpp"
#include "dst/sweep/record.hpp"

namespace dst::sweep {

struct RunTask {
  PlannedRun run;
  std::vector<std::string> families;  // every family of the workflow that contains this run
  std::string reason;                 // why it must run (for --explain and logs)
  // --forcerun/--forceall of a run that may be done: the attempt runs in
  // runs/<id>/forced/ and replaces run.h5 and the record only once it succeeded,
  // so a forced run that fails leaves the finished one in place.
  bool forced = false;
  // A run of a family with warm_start (dst make keeps its end_state.h5: another run
  // may start from it).
  bool in_warm_start_family = false;
};

// Where an attempt of this task writes: the run's folder, or its forced/
// subfolder for a forced task (record, log and claim stay in the run's folder).
RunPaths AttemptPaths(const std::string& results_dir, const RunTask& task);

enum class RunOutcome {
  kDone,         // record written
  kFailed,       // failed.json written; the log says why
  kInterrupted,  // stopped by a signal; its checkpoint lets the next attempt resume
  kClaimedElsewhere,
};

struct FinishedRun {
  RunOutcome outcome = RunOutcome::kFailed;
  std::string reason;
  double wall_seconds = 0;
};

// The runner executable: DST_RUNNER if set, else this very binary.
std::string DefaultRunner();

// The run's own last word: the last line its engine wrote to log.txt in this
// attempt (after the "# dst make" line PrepareRun writes), which for a failed run
// is its error and for a running or stopped one its progress ("shear: strain
// 13.0/20.0 ... ETA 14min"); "" when it wrote nothing. Only the log's tail is read.
std::string LastLogLine(const std::string& log);

// Writes run.yaml (with the warm-start source's run.h5, else its end_state.h5, as
// initial.from), drops a stale summary.json, and returns the argv
// `RUNNER run run.yaml -o DIR`. Throws std::runtime_error if the warm-start source
// has neither file.
std::vector<std::string> PrepareRun(const std::string& results_dir, const RunTask& task, const std::string& runner);

// Reads the result of a finished attempt: exit code + summary.json -> record.json
// (done) or failed.json (failed). Releases nothing: the caller owns the claim.
FinishedRun FinishRun(const std::string& results_dir, const RunTask& task, int exit_code, double wall_seconds,
                      const std::string& runner);

// Claims, prepares, runs to completion and finishes one run (used by Slurm tasks).
FinishedRun ExecuteOne(const std::string& results_dir, const RunTask& task, const std::string& runner);

struct LocalOptions {
  std::string results_dir = "results";
  std::string runner;  // empty: DefaultRunner()
  int jobs = 0;        // 0: the number of cores
  bool keep_going = false;
};

struct ExecutionReport {
  int done = 0;
  int failed = 0;
  int skipped = 0;  // not started: a dependency failed, or stopped early without -k
  bool interrupted = false;
  std::vector<std::string> failed_ids;
};

// Runs the tasks on a pool of worker processes; warm-started runs wait for their
// source. Progress (done, failed, running, ETA) goes to stdout.
ExecutionReport ExecuteLocally(const std::vector<RunTask>& tasks, const LocalOptions& options);

}  // namespace dst::sweep
