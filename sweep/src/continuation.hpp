// Which finished run a planned run may go on from instead of starting fresh
// (dst run --continue-from): raising a family's run.max_time or run.strain then
// costs only the extra shear. The engine decides whether the continuation gives a
// straight run's bits (RunOptions::continue_from); this only finds the candidate.
#pragma once

#include <string>

#include "dst/engine/config.hpp"
#include "dst/sweep/executor.hpp"

namespace dst::sweep {

// The id of the done run in results_dir/runs, other than the task's own, whose
// run.yaml differs from `config` (the run file the task will be given) only in
// run.strain and run.max_time (ContinuationProblem), that has its run.h5, the same
// warm-start source and the longest shear of such runs; "" when there is none.
// The runs' files are read once per process and results folder.
std::string FindRunToContinue(const std::string& results_dir, const RunTask& task, const dst::RunConfig& config);

// What PrepareRun would go on from for this task (FindRunToContinue with the run
// file it would write), or "": a forced task, one with a checkpoint to resume, or
// one whose warm-start source has neither run.h5 nor end_state.h5 yet goes on
// from nothing.
std::string PlannedContinuation(const std::string& results_dir, const RunTask& task);

}  // namespace dst::sweep
