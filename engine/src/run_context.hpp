// What the phases of one run share: the configuration, the archive being built
// (state, counters, series, snapshots), the neighbour list and force parameters,
// where a fault would be reported, the clocks and the progress callback, and the
// integrator seam of the measured shear (BeginStep/FinishStep). The phase drivers
// (phases.hpp) step it; Simulation (simulation.cpp) runs them in order.
#pragma once

#include <chrono>
#include <limits>
#include <optional>
#include <string>

#include "checkpoint.hpp"
#include "diagnostics.hpp"
#include "dst/engine/config.hpp"
#include "dst/engine/dynamics.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "rkc.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/engine/simulation.hpp"

namespace dst {

struct RunContext {
  RunContext(const RunConfig& config, const Provenance& provenance, const RunOptions& options);

  // output_dir/name.
  std::string Path(const char* name) const;
  bool StopRequested() const { return opt.stop_requested && opt.stop_requested->load(); }

  // One force evaluation; returns false (and fills blow_up) on a numerical fault.
  // keep_pair_forces: this step measures (band sample, snapshot), so list.forces
  // must hold every pair's force; otherwise the fused kernel skips storing them.
  bool Forces(double dt, bool keep_pair_forces = false);
  // The integrator's seam in the measured shear (explicit Euler, or rkc when
  // rkc is set). BeginStep evaluates the forces of the state that starts the step
  // (sampling and snapshots read them, with the overlap checks); FinishStep
  // advances to the next state and returns the largest non-affine displacement of
  // a free disk (or < 0 on a fault, with blow_up set).
  bool BeginStep(const MotionParams& mp, double dt, bool measures);
  double FinishStep(const MotionParams& mp, double dt);
  // list.forces for the current positions without advancing the contact history.
  void RefreshPairForces();
  // false (with blow_up set) when ParticleFault finds a fault.
  bool CheckParticles();

  void Sample();
  void TakeSnapshot();
  // Banks the session's time into the counters and writes output_dir/checkpoint.h5.
  void WriteCheckpoint();
  // Continues from output_dir/checkpoint.h5 when resuming is on and it exists.
  bool TryResume();
  // Otherwise goes on from opt.continue_from when its end is a checkpoint step
  // (false, with a note, when not); throws std::invalid_argument when that run may
  // not be continued by this one (ContinuationProblem, another config, not finished).
  // A source that stopped on its error target is this run's result as it stands:
  // ended_on_target then holds the source's reason, and there is nothing to shear.
  bool TryContinue();

  // Called once the state exists (fresh, warm or resumed): the smallest drag (the
  // time step's) and the lift-off gap.
  void DeriveStateBounds();

  // Reports progress at most every progress_interval_seconds (always if force).
  void Report(Phase phase, double strain, double target, long step, bool force = false);
  // The phase that starts now: the progress estimate counts from here.
  void StartPhaseClock(double strain);

  // The measured shear (the paper's model) and, drained, the settling device.
  MotionParams MeasuredMotion() const { return MeasuredShearMotion(cfg, a.state); }
  MotionParams DrainedSettleMotion() const;

  const RunConfig cfg;
  const RunOptions opt;
  const Units units;
  RunArchive a;
  NeighborList list{kRunNeighborSkin};
  ForceParams fp;
  ForceStats last_stats;
  std::optional<RkcStepper> rkc;  // run.integrator: rkc, set by the shear driver
  std::string blow_up;
  FaultSite site;
  bool need_compaction = true;
  // Set by TryContinue from a source that stopped on run.target_rel_error: a straight
  // run of this longer configuration stops at the same step for the same reason.
  std::optional<std::string> ended_on_target;
  double liftoff_gap = std::numeric_limits<double>::infinity();
  double min_zeta = 0.0;
  SessionClock clock;

 private:
  // The source's archive as this run's, under this run's provenance.
  void AdoptContinuedArchive(RunArchive saved);

  std::chrono::steady_clock::time_point last_report_{};
  double phase_start_seconds_ = 0.0;
  double phase_start_strain_ = 0.0;
};

}  // namespace dst
