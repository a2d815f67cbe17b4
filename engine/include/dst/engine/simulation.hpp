// One run from a validated RunConfig to a run file: start (fresh packing, warm
// start or checkpoint), compaction, settling, measured shear, summary.
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>

#include "dst/engine/config.hpp"
#include "dst/engine/dynamics.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/engine/summary.hpp"

namespace dst {

enum class Phase { kCompaction, kSettling, kShear };
const char* ToString(Phase p);

struct Progress {
  Phase phase = Phase::kShear;
  double strain = 0.0, strain_target = 0.0;  // of the current phase
  double phi = 0.0, eta = 0.0;               // latest sample (shear phase)
  double elapsed_seconds = 0.0;
  double eta_seconds = -1.0;  // estimated time to finish the phase; < 0 unknown
  long step = 0;
};

// A finished run to go on from (dst run --continue-from, and dst make when it finds
// one): its run.h5 ended at its run.strain or run.max_time, and this run differs
// from it only in those two keys and shears further. The continuation gives the
// bits of a straight run of this configuration (test Continuation.*) or is not made.
struct Continuation {
  std::string run_file;     // the source's run.h5 (final state, counters, series)
  RunConfig config;         // the source's configuration
  std::string config_hash;  // and its hash, which run_file must carry
};

// "" when `target` may go on from a finished run of `source`: equal but for
// run.strain and run.max_time, a longer shear, and the same checkpoint and
// target-test schedule (the checkpoints rebuild the neighbour list, so they fix the
// bits). Otherwise the first reason it may not, naming the key.
std::string ContinuationProblem(const RunConfig& source, const RunConfig& target);
// The most strain the measured shear runs: run.strain, or less by run.max_time.
double ShearLength(const RunConfig& config);

struct RunOptions {
  std::string output_dir;  // run.h5 and checkpoint.h5 go here
  std::function<void(const Progress&)> on_progress;
  double progress_interval_seconds = 1.0;
  const std::atomic<bool>* stop_requested = nullptr;  // set by a signal handler
  bool resume = true;  // continue from output_dir/checkpoint.h5 when it matches
  // Without a checkpoint to resume: go on from this finished run instead of
  // starting fresh, when its end is a step where this run would rebuild its
  // neighbour list anyway (a checkpoint step); else start fresh, saying why.
  std::optional<Continuation> continue_from;
  // Tests only, never reached from YAML or the command line: the size from which
  // the disks are re-sorted (disk_order.hpp, kSortDisksFromN), so that a small
  // test run can exercise the re-sort. It changes the bits of such a run.
  int sort_disks_from_n_for_tests = 0;  // 0: kSortDisksFromN
};

// Internal units of a run (the engine's conventions, derived from the config).
struct Units {
  double pressure = 1.0;  // P (pressure mode); 0 in volume mode
  double gammadot = 0.0;
  double kn = 0.0, kt = 0.0;
  // The paper's critical load f_cl as a force in these units: f_cl/(P d) (the YAML's
  // friction.fcl) under pressure control, 1 (the force unit) under volume control.
  double critical_load = 0.0;
};
Units DeriveUnits(const RunConfig& config);

// The time step from the stability bound: dt = dt_factor * min zeta_i / k_n.
// Compaction and settling always step with it (explicit Euler).
double StableTimeStep(const RunConfig& config, double min_zeta);
// The measured shear's time step: StableTimeStep scaled by the integrator's
// stability bound over Euler's (beta/2; 1 for euler and adaptive).
double IntegratorTimeStep(const RunConfig& config, double min_zeta);

// The overlap bound before shearing (compaction and settling, whose states are
// discarded): 3 x run.max_overlap, at most 0.5 (never below run.max_overlap).
// Compaction presses under 10 P, then relaxes unsheared under P; the packing then
// dilates at the start of a high-J run, and that squeezes a pair smoothly past 0.1 (seed 2 of paper_clm_gd at J = 0.1, f_cl/(gammadot eta0 d)
// = 100: a peak of 0.103 over ~100 steps, changing 0.1 % a step), which the
// measured state never reaches; a numerical blow-up grows past any bound within a
// few steps. The shear phase keeps run.max_overlap.
double TransientOverlapBound(const RunSettings& run);

// The motion of the measured shear: the paper's model, drag relative to the
// affine flow V^a = gammadot (y - y_mid) x and nothing else (never drained), the
// top wall under the load P lx (pressure control) or fixed (volume control).
MotionParams MeasuredShearMotion(const RunConfig& config, const SystemState& s);

// Runs (or resumes, or recognises as complete) one simulation. Configuration or
// I/O problems throw std::runtime_error; numerical trouble and interruptions are
// run outcomes reported in the summary's termination and message.
RunSummary RunSimulation(const RunConfig& config, const Provenance& provenance,
                         const RunOptions& options);

// What a run in progress would report if it ended at its checkpoint (`dst show
// CHECKPOINT.h5`): the checkpoint's series summarised as the run's end summarises
// it (the transient, the blocking errors and whether they converged, the drift
// tests), with termination kInterrupted, a message giving the strain reached, and
// the wall and CPU time banked at the checkpoint. config is the run's (the resolved
// YAML the checkpoint carries, validated by the caller).
RunSummary SummaryIfEndedNow(const RunArchive& checkpoint, const RunConfig& config);

}  // namespace dst
