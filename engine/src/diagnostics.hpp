// The blow-up diagnostics of a run: where a numerical fault happened and what to
// change. Each function is given the facts and returns the message ("" when all
// is well), so the messages can be tested without provoking a blow-up.
#pragma once

#include <string>

#include "dst/engine/config.hpp"
#include "dst/engine/dynamics.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/engine/simulation.hpp"
#include "dst/engine/state.hpp"

namespace dst {

// TransientOverlapBound = max(max_overlap, min(kFactor * max_overlap, kCap)); the
// blow-up message names the same two numbers.
inline constexpr double kTransientOverlapFactor = 3.0;
inline constexpr double kTransientOverlapCap = 0.5;

// Where in the run a fault happened. Shear steps count in the run's LoopCounters;
// compaction and settling count their own steps (the shear step counter is
// still 0 there).
struct FaultSite {
  bool shearing = false;
  long phase_steps = 0;
  double phase_strain = 0.0;

  // "at step 12, strain 0.3" (shear) or "at step 12 of this phase (...)".
  std::string Where(const LoopCounters& shear) const;
  // The overlap bound in force here, named as the user sets it.
  std::string BoundName(double bound) const;
  // run.max_overlap while shearing, TransientOverlapBound before.
  double OverlapBound(const RunSettings& run) const;
};

// An overlap beyond the bound: the worst pair and the overlap a step before.
struct OverlapFault {
  double overlap = 0.0;           // of the pair diameter, this step
  double previous_overlap = 0.0;  // the step before (0: none yet)
  int worst_i = -1, worst_j = -1;
  double bound = 0.0;
};

// Names the likely cause: a shear rate too high for the stiffness, a load the
// springs cannot carry (the overlap rose smoothly) or a time step too large.
std::string OverlapFaultMessage(const OverlapFault& fault, const RunConfig& config, const Units& units,
                                const FaultSite& site, const LoopCounters& counters);

// A wall or disk that is no longer finite, a disk through a wall, or a wall that
// lifted off (gap beyond liftoff_gap): the message, or "" when none happened.
std::string ParticleFault(const SystemState& s, double liftoff_gap, const RunConfig& config,
                          const FaultSite& site, const LoopCounters& counters);

}  // namespace dst
