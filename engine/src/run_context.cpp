#include "run_context.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "disk_order.hpp"
#include "measure.hpp"
#include "packing.hpp"
#include "dst/version.hpp"
#include "sampler.hpp"

namespace dst {

RunContext::RunContext(const RunConfig& config, const Provenance& provenance, const RunOptions& options)
    : cfg(config), opt(options), units(DeriveUnits(config)) {
  a.provenance = provenance;
  a.control_mode = config.control.mode;
  if (a.provenance.git_describe.empty()) a.provenance.git_describe = kGitDescribe;
  a.provenance.seed = config.system.seed;
  fp.kn = units.kn;
  fp.kt = units.kt;
  fp.model = config.friction.model;
  fp.mu = config.friction.mu;
  fp.critical_load = units.critical_load;
  fp.threads = config.run.threads;
}

std::string RunContext::Path(const char* name) const {
  return (std::filesystem::path(opt.output_dir) / name).string();
}

MotionParams RunContext::DrainedSettleMotion() const {
  // A preparation device only: the fluid dilates with the gap, V^a_y =
  // (dh/dt)(y - y_bottom)/h, so the gap relaxes from the compacted to the sheared
  // density in ~1000 eta0/P instead of draining every disk through the fluid.
  MotionParams mp = MeasuredMotion();
  mp.drained = true;
  return mp;
}

void RunContext::DeriveStateBounds() {
  min_zeta = std::numeric_limits<double>::infinity();
  for (int k = 0; k < a.state.n_free; ++k) min_zeta = std::min(min_zeta, a.state.p.zeta[k]);
  // Walls lift off when the global area fraction falls below 0.15: no dense
  // suspension is left to measure.
  liftoff_gap = a.state.free_area / (a.state.lx * kLiftoffAreaFraction) + a.state.wall_radius_bottom + a.state.wall_radius_top;
}

void RunContext::StartPhaseClock(double strain) {
  phase_start_seconds_ = clock.WallSeconds(a.counters);
  phase_start_strain_ = strain;
}

void RunContext::Report(Phase phase, double strain, double target, long step, bool force) {
  if (!opt.on_progress) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && std::chrono::duration<double>(now - last_report_).count() < opt.progress_interval_seconds) return;
  last_report_ = now;
  Progress p;
  p.phase = phase;
  p.strain = strain;
  p.strain_target = target;
  p.step = step;
  p.elapsed_seconds = clock.WallSeconds(a.counters);
  const double phase_seconds = p.elapsed_seconds - phase_start_seconds_;
  const double done = strain - phase_start_strain_;
  if (done > 0 && target > strain) p.eta_seconds = phase_seconds * (target - strain) / done;
  const auto& v = a.series.values;
  if (auto it = v.find("phi"); it != v.end() && !it->second.empty()) p.phi = it->second.back();
  if (auto it = v.find("eta"); it != v.end() && !it->second.empty()) p.eta = it->second.back();
  opt.on_progress(p);
}

bool RunContext::Forces(double dt, bool keep_pair_forces) {
  fp.dt = dt;
  fp.keep_pair_forces = keep_pair_forces;
  if (list.NeedsRebuild(a.state)) {
    list.Build(a.state);
    ++a.counters.list_builds;
  }
  OverlapFault fault;
  fault.previous_overlap = last_stats.max_rel_overlap;
  last_stats = ComputeContactForces(a.state, list, fp);
  fault.bound = site.OverlapBound(cfg.run);
  // !(x <= bound) also catches NaN.
  if (last_stats.max_rel_overlap <= fault.bound) return true;
  // The overlaps depend on the positions only: a second, storing pass finds the
  // same worst pair (the history it advances is discarded with the failed run).
  if (!keep_pair_forces) RefreshPairForces();
  LocateWorstOverlap(list, &last_stats.worst_i, &last_stats.worst_j);
  fault.overlap = last_stats.max_rel_overlap;
  // Named by creation label, as the run file's snapshots are (disk_order.hpp).
  const std::vector<int>& label = a.state.p.id;
  const auto named = [&](int k) { return label.empty() || k < 0 ? k : label[static_cast<std::size_t>(k)]; };
  fault.worst_i = named(last_stats.worst_i);
  fault.worst_j = named(last_stats.worst_j);
  blow_up = OverlapFaultMessage(fault, cfg, units, site, a.counters);
  return false;
}

bool RunContext::BeginStep(const MotionParams& mp, double dt, bool measures) {
  if (!rkc) return Forces(dt, measures);
  // The springs are part of rkc's state: this evaluation projects them (dt = 0).
  if (!Forces(0.0, measures)) return false;
  ComputeVelocities(a.state, mp);
  rkc->BeginStep(a.state, list);
  return true;
}

double RunContext::FinishStep(const MotionParams& mp, double dt) {
  if (!rkc) return AdvanceEuler(a.state, mp, dt);
  std::string why;
  if (!rkc->FinishStep(a.state, list, fp, mp, dt, 0.25 * list.skin(), &why)) {
    blow_up = why + " " + site.Where(a.counters);
    return -1.0;
  }
  return rkc->last_max_move();
}

void RunContext::RefreshPairForces() {
  const std::vector<double> xi_x = list.xi_x, xi_y = list.xi_y;
  fp.keep_pair_forces = true;
  ComputeContactForces(a.state, list, fp);
  list.xi_x = xi_x;
  list.xi_y = xi_y;
}

bool RunContext::CheckParticles() {
  blow_up = ParticleFault(a.state, liftoff_gap, cfg, site, a.counters);
  return blow_up.empty();
}

void RunContext::Sample() { RecordSample(&a, list, cfg, units); }

void RunContext::TakeSnapshot() {
  Snapshot sn;
  sn.step = a.counters.step;
  sn.time = a.counters.time;
  sn.strain = a.counters.strain;
  sn.gap = a.state.gap();
  // By creation label, so each disk keeps its column across snapshots whatever
  // re-sorts came between (disk_order.hpp).
  const Particles& p = a.state.p;
  const std::vector<int> slot = SlotOfLabel(p);
  const std::vector<int> frictional = FrictionalContactCounts(a.state, list);
  sn.x.resize(p.size());
  sn.y.resize(p.size());
  sn.theta.resize(p.size());
  sn.frictional_contacts.resize(p.size());
  for (std::size_t label = 0; label < p.size(); ++label) {
    const auto k = static_cast<std::size_t>(slot[label]);
    sn.x[label] = p.x[k];
    sn.y[label] = p.y[k];
    sn.theta[label] = p.theta[k];
    sn.frictional_contacts[label] = frictional[k];
  }
  a.snapshots.push_back(std::move(sn));
}

void RunContext::WriteCheckpoint() {
  clock.Bank(&a.counters);
  WriteCheckpointFile(Path("checkpoint.h5"), &a, list);
}

bool RunContext::TryResume() {
  if (!opt.resume) return false;
  std::optional<RunArchive> saved = ReadCheckpointToResume(Path("checkpoint.h5"), a.provenance);
  if (!saved) return false;
  a = std::move(*saved);
  a.control_mode = cfg.control.mode;
  AssignDrag(a.state);  // derived from the radii, so not stored
  list.Build(a.state);
  list.SetHistory(a.history.i, a.history.j, a.history.xi_x, a.history.xi_y);
  need_compaction = false;
  return true;
}

void RunContext::AdoptContinuedArchive(RunArchive saved) {
  // The source's whole cost is its summary's: its run file's counters hold the time
  // banked at its last checkpoint, without the shear after it.
  if (std::isfinite(saved.summary.cpu_seconds)) saved.counters.cpu_seconds = saved.summary.cpu_seconds;
  if (std::isfinite(saved.summary.wall_seconds)) saved.counters.wall_seconds = saved.summary.wall_seconds;
  saved.provenance = a.provenance;
  saved.has_summary = false;
  saved.summary = {};
  // As a resume does (ReadCheckpointToResume): observables an older build did not
  // sample are unknown before this point.
  for (const char* name : kObservables)
    if (!saved.series.values.count(name))
      saved.series.values[name].assign(saved.series.size(), std::numeric_limits<double>::quiet_NaN());
  a = std::move(saved);
  a.control_mode = cfg.control.mode;
  AssignDrag(a.state);  // derived from the radii, so not stored
}

bool RunContext::TryContinue() {
  if (!opt.continue_from) return false;
  const Continuation& from = *opt.continue_from;
  if (std::string why = ContinuationProblem(from.config, cfg); !why.empty())
    throw std::invalid_argument(fmt::format("cannot continue {}: {}", from.run_file, why));
  RunArchive saved = ReadRunArchive(from.run_file);
  if (saved.provenance.config_hash != from.config_hash)
    throw std::invalid_argument(fmt::format("cannot continue {}: it was made by configuration {}, not {}",
                                            from.run_file, saved.provenance.config_hash, from.config_hash));
  const bool stopped_on_target = saved.has_summary && saved.summary.termination == Termination::kTargetErrorReached;
  if (!saved.has_summary || !(saved.summary.termination == Termination::kCompleted || stopped_on_target))
    throw std::invalid_argument(fmt::format(
        "cannot continue {}: it ended {} ({}), not at its run.strain, run.max_time or error target", from.run_file,
        saved.has_summary ? ToString(saved.summary.termination) : "without a summary", saved.summary.message));
  if (stopped_on_target) {
    // The target test reads only the samples and the run.target_* keys, which
    // ContinuationProblem has found equal, at strains it has found equal too; the
    // source stopped before its own cap, so before this one's. A straight run of this
    // configuration therefore takes the same steps and stops at the same one: the
    // source, with its samples, final snapshot and contact history, is that run.
    ended_on_target = saved.summary.message;
    AdoptContinuedArchive(std::move(saved));
    list.Build(a.state);  // only for a final snapshot the source lacks (Simulation::Run)
    list.SetHistory(a.history.i, a.history.j, a.history.xi_x, a.history.xi_y);
    need_compaction = false;
    fmt::print(stderr, "continuing {}: it stopped on its error target at strain {:.6g}, where this run stops too\n",
               from.run_file, a.counters.strain);
    return true;
  }
  // A straight run rebuilds its neighbour list at each checkpoint step (Shear), and
  // a continuation must rebuild where it starts: the two agree to the last bit only
  // when the source ended on a checkpoint step.
  const LoopCounters& c = saved.counters;
  if (!(cfg.run.checkpoint_every > 0 && c.next_checkpoint <= c.strain)) {
    fmt::print(stderr,
               "note: {} ended at strain {:.6g}, between two checkpoints (the next at {:.6g}); going on from there "
               "would change the last bits against a straight run, so this run starts from scratch\n",
               from.run_file, c.strain, c.next_checkpoint);
    return false;
  }
  // The final snapshot closes a finished run (Simulation::Run); a straight run takes
  // none at that step, and takes the next scheduled one itself.
  if (!saved.snapshots.empty() && saved.snapshots.back().step == c.step) saved.snapshots.pop_back();
  AdoptContinuedArchive(std::move(saved));
  list.Build(a.state);
  list.SetHistory(a.history.i, a.history.j, a.history.xi_x, a.history.xi_y);
  need_compaction = false;
  fmt::print(stderr, "continuing {} from strain {:.6g}\n", from.run_file, a.counters.strain);
  return true;
}

}  // namespace dst
