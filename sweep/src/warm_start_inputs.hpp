// Warm starts as inputs of dst make (docs/workflows.md, "Warm starts"): which file
// a warm start from a done run reads (its run.h5, else its committed end_state.h5),
// when a source makes the runs warm-started from it stale, and the end states dst
// make writes for done runs that still have their run.h5.
#pragma once

#include <string>
#include <vector>

#include "dst/engine/config.hpp"
#include "dst/sweep/executor.hpp"
#include "dst/sweep/family.hpp"
#include "dst/sweep/record.hpp"

namespace dst::sweep {

// What a run warm-started from a done run starts from: the source's run.h5, else
// its end_state.h5 when that is intact (the same state, a fraction of the size),
// else nothing and why.
struct WarmStartInput {
  std::string path;     // the file initial.from names; empty when there is none
  std::string problem;  // why there is none: "it has neither run.h5 nor end_state.h5", ...
  bool from_end_state = false;
};
WarmStartInput FindWarmStartInput(const std::string& results_dir, const std::string& source_id);

// Why a run that has a valid record must run again because of its warm-start
// source, or "": the source is not done, was redone since (its record's hash
// differs from the one this run's record holds), or lost its run.h5 and has no
// intact end_state.h5 while this run still has its own run.h5 (a fresh clone has
// no run.h5 at all, and recomputes nothing; a kept end state is the same state).
std::string WarmStartSourceProblem(const std::string& results_dir, const std::string& run_id,
                                   const std::string& source_id, const RunStatus& source_status);

// Whether a run that has its run.h5 lacks an intact end_state.h5 (none, or a
// damaged one): dst make then writes it from run.h5.
bool LacksEndState(const std::string& results_dir, const std::string& run_id);

// Writes runs/<id>/end_state.h5 from runs/<id>/run.h5 (atomically; mode is the
// run's control mode, which the unit attributes follow). Throws naming the file.
void WriteEndStateFromRunFile(const std::string& results_dir, const std::string& run_id, dst::ControlMode mode);

// --explain: "; warm-starts from the end_state.h5 of <id>" when the task would start
// from its source's end state: the source is not among the runs to run first (which
// leave a run.h5) and its run.h5 is gone; else "".
std::string EndStateStartNote(const std::string& results_dir, const RunTask& task, const std::vector<RunTask>& to_run);

// The line -n and --explain print for the end states a make would write:
// "would write end_state.h5 of N done run(s) from their run.h5" (--explain names them).
std::string DescribeEndStatesToWrite(const std::vector<PlannedRun>& runs, bool dry_run, bool explain);

// Writes the end state of each run from its run.h5 and says how many it wrote. A
// failure is a warning on stderr: the run and its results stand, and the next
// make tries again.
void WriteMissingEndStates(const std::string& results_dir, const std::vector<PlannedRun>& runs);

}  // namespace dst::sweep
