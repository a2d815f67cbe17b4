// The phase drivers of one run, in the order Simulation runs them: the start
// (fresh packing or warm start), compaction, the two-stage settling (drained,
// then undrained) and the measured shear. Each steps a RunContext; compaction
// and settling step with explicit Euler, the shear through the context's
// integrator seam (BeginStep/FinishStep).
#pragma once

#include <string>

#include "dst/engine/summary.hpp"
#include "run_context.hpp"

namespace dst {

// A random packing of the configuration; it needs compaction.
void StartFresh(RunContext& run);
// The geometry and contact history of initial.from, a run.h5 or an end_state.h5
// (ReadEndState; throws when its n or lx differ); needs compaction only under
// volume control at another phi.
void StartFromEarlierRun(RunContext& run);

// Compaction, unsheared and drained: under pressure control a frictionless stage
// under 10 P, then one under P with the run's rule; under volume control the wall
// moves to this run's phi. false (with run.blow_up set) on a numerical fault or a
// stage that never settles; true also when a stop was requested.
bool Compact(RunContext& run);

// Settling (pressure control only): run.settle_strain or run.settle_time sheared
// drained, then run.undrained_settle_time under the measured model. false (with
// run.blow_up set) on a fault.
bool Settle(RunContext& run);

// How the measured shear ended: Simulation turns it into the RunSummary.
struct ShearEnd {
  Termination termination = Termination::kCompleted;
  std::string message;
};

// The strains at which the measured shear checkpoints (and rebuilds its neighbour
// list, phases.cpp) and tests the target error: part of a run's bits, so a
// continuation must keep them (ContinuationProblem).
struct ShearSchedule {
  double strain_cap;
  double checkpoint_interval;
  double target_check_every;
};
ShearSchedule MakeShearSchedule(const RunConfig& cfg, double gammadot);

// The measured shear up to ShearStrainCap, sampling, snapshotting and
// checkpointing, with the target-error stop and the stop flag.
ShearEnd Shear(RunContext& run);

}  // namespace dst
