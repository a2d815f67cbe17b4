#include "phases.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "dst/engine/end_state.hpp"
#include "disk_order.hpp"
#include "packing.hpp"
#include "sampler.hpp"

namespace dst {

void StartFresh(RunContext& run) {
  run.a.state = CreateRandomPacking(run.cfg);
  run.list.Build(run.a.state);
  run.need_compaction = true;
}

void StartFromEarlierRun(RunContext& run) {
  const RunConfig& cfg = run.cfg;
  // A run.h5 or an end_state.h5: both hold the final state and history read here.
  EndState earlier = ReadEndState(cfg.initial.from);
  const SystemState& e = earlier.state;
  if (e.n_free != cfg.system.n || std::abs(e.lx - cfg.system.lx) > 1e-12)
    throw std::runtime_error(fmt::format(
        "initial.from: {} has n = {}, lx = {}, but this run has system.n = {}, system.lx = {}",
        cfg.initial.from, e.n_free, e.lx, cfg.system.n, cfg.system.lx));
  run.a.state = earlier.state;
  // Only the geometry and the contact history carry over; velocities, friction
  // coefficients and drags follow this run's configuration.
  SystemState& s = run.a.state;
  std::fill(s.p.vx.begin(), s.p.vx.end(), 0.0);
  std::fill(s.p.vy.begin(), s.p.vy.end(), 0.0);
  std::fill(s.p.omega.begin(), s.p.omega.end(), 0.0);
  s.v_top = 0.0;
  AssignDrag(s);
  AssignFriction(s, cfg);
  run.list.Build(s);
  run.list.SetHistory(earlier.history.i, earlier.history.j, earlier.history.xi_x, earlier.history.xi_y);
  if (cfg.control.mode == ControlMode::kVolume) {
    const double target_gap = s.free_area / (s.lx * cfg.control.phi) + s.wall_radius_bottom + s.wall_radius_top;
    if (std::abs(target_gap - s.gap()) > 1e-9) {
      run.need_compaction = true;  // move the wall to this run's phi
      return;
    }
  }
  run.need_compaction = false;
}

namespace {

// Pressure control: stage 1 falls under ten times the load (the free fall under
// P alone is slow: the wall drains through its own drag); stage 2 relaxes under P
// itself.
bool CompactUnderLoad(RunContext& run, MotionParams mp, double dt) {
  SystemState& s = run.a.state;
  const double zeta_wall = run.a.state.top_wall_drag();
  mp.wall = WallMotion::kPressureLoad;
  mp.zeta_wall = zeta_wall;
  for (const double load_factor : {10.0, 1.0}) {
    mp.load = load_factor * run.units.pressure * s.lx;
    // Stage 1 is frictionless: under 10 P a CLM packing would be fully frictional,
    // store tangential springs at ten times the run's forces and (at high J) blow
    // up once sheared. Stage 2 relaxes under P with the run's own friction rule.
    run.fp.model = load_factor > 1.0 ? FrictionModel::kFrictionless : run.cfg.friction.model;
    run.site.phase_steps = 0;
    run.site.phase_strain = 0.0;
    const double fall_speed = mp.load / zeta_wall;
    // Generous: at 948 disks a stage settles within seconds (< 1e6 steps), the
    // gap relaxing over ~1000 eta0/P. One that has not settled after 5e4 eta0/P
    // of its load (~1.3e7 steps at the default dt, minutes) never will: the disks
    // jitter without a blow-up, as a dt_factor past the stability limit makes
    // them (dt_factor 0.8 at J = 1e-2 ran 1.8e7 steps at a fixed gap before this
    // bound, which was 1e5/fall_speed, i.e. ~4e6 eta0/P).
    const double stage_pressure = mp.load / s.lx;
    const double max_time = 5e4 / stage_pressure;  // eta0 = 1
    int calm_checks = 0;
    double wall_force = 0.0;
    for (double t = 0.0; t < max_time; t += dt) {
      if (!run.Forces(dt)) return false;
      AdvanceEuler(s, mp, dt);
      ++run.a.counters.compaction_steps;
      ++run.site.phase_steps;
      if (run.a.counters.compaction_steps % 1000 == 0) {
        wall_force = 0.0;
        for (int k = s.first_top(); k < s.total(); ++k) wall_force += s.p.fy[k];
        const bool balanced = std::abs(wall_force - mp.load) < 0.05 * mp.load;
        const bool calm = std::abs(s.v_top) < 1e-2 * fall_speed;  // the settling phase does the rest
        calm_checks = (balanced && calm) ? calm_checks + 1 : 0;
        if (calm_checks >= 3) break;
        run.Report(Phase::kCompaction, s.gap(), 0.0, run.a.counters.compaction_steps);
        if (run.StopRequested()) return true;
      }
    }
    if (calm_checks < 3) {
      run.blow_up = fmt::format(
          "compaction under {:g} P did not settle {}: after {:.3g} eta0/P (of that load) the wall force is {:.3g} of "
          "the load and the wall moves at {:.2g} of its free-fall speed; the disks jitter without a blow-up, "
          "as they do past the stability limit: lower run.dt_factor (now {})",
          load_factor, run.site.Where(run.a.counters), max_time * stage_pressure, wall_force / mp.load,
          s.v_top / fall_speed, run.cfg.run.dt_factor);
      return false;
    }
  }
  return true;
}

// Volume control: the wall moves at a constant speed to this run's phi.
bool CompactToVolume(RunContext& run, MotionParams mp, double dt) {
  SystemState& s = run.a.state;
  const double target_gap =
      s.free_area / (s.lx * run.cfg.control.phi) + s.wall_radius_bottom + s.wall_radius_top;
  mp.wall = WallMotion::kConstantSpeed;
  mp.wall_speed = target_gap < s.gap() ? -0.05 : 0.05;
  while ((mp.wall_speed < 0) ? (s.gap() > target_gap) : (s.gap() < target_gap)) {
    if (!run.Forces(dt)) return false;
    AdvanceEuler(s, mp, dt);
    ++run.a.counters.compaction_steps;
    if (run.a.counters.compaction_steps % 2000 == 0) {
      run.Report(Phase::kCompaction, std::abs(s.gap() - target_gap), 0.0, run.a.counters.compaction_steps);
      if (run.StopRequested()) return true;
    }
  }
  // Land the wall exactly on the target (a move below one step's travel).
  const double shift = s.y_bottom + target_gap - s.y_top;
  for (int k = s.first_top(); k < s.total(); ++k) s.p.y[k] += shift;
  s.y_top += shift;
  s.v_top = 0.0;
  return true;
}

// settle_strain sheared with mp at the stable Euler step; then the particle checks.
bool SettleFor(RunContext& run, double settle_strain, const MotionParams& mp) {
  SystemState& s = run.a.state;
  const double dt = StableTimeStep(run.cfg, run.min_zeta);
  run.StartPhaseClock(0.0);
  run.site.phase_steps = 0;
  for (double strain = 0.0; strain < settle_strain; strain += run.units.gammadot * dt) {
    run.site.phase_strain = strain;
    if (!run.Forces(dt)) return false;
    AdvanceEuler(s, mp, dt);
    ++run.a.counters.compaction_steps;
    if (++run.site.phase_steps % 2000 == 0) {
      run.Report(Phase::kSettling, strain, settle_strain, run.site.phase_steps);
      if (run.StopRequested()) break;
    }
  }
  return run.CheckParticles();
}

}  // namespace

bool Compact(RunContext& run) {
  // Unsheared and drained, so the packing starts near the density it will shear at.
  MotionParams mp;
  mp.gammadot = 0.0;
  mp.drained = true;
  const double dt = StableTimeStep(run.cfg, run.min_zeta);
  run.StartPhaseClock(0.0);
  // The load stages switch friction off; every way out of Compact restores it.
  struct RestoreFriction {
    ForceParams& fp;
    FrictionModel model;
    ~RestoreFriction() { fp.model = model; }
  } restore{run.fp, run.cfg.friction.model};
  return run.cfg.control.mode == ControlMode::kPressure ? CompactUnderLoad(run, mp, dt)
                                                         : CompactToVolume(run, mp, dt);
}

bool Settle(RunContext& run) {
  const RunConfig& cfg = run.cfg;
  if (cfg.control.mode != ControlMode::kPressure) return true;
  // 1. Drained: the top wall moves at (F - P Lx)/zeta_w with zeta_w the sum of its
  // disks' drags, so the gap relaxes to its sheared value in ~1000 eta0/P whatever J
  // (measured at J = 0.1: the gap dilates from 24 to 33 d, 95 % of it within
  // 1000 eta0/P), i.e. 100 strain at J = 0.1 but 0.1 strain at J = 1e-4.
  const double drained_strain = std::max(cfg.run.settle_strain, cfg.run.settle_time * run.units.gammadot);
  if (drained_strain > 0 && !SettleFor(run, drained_strain, run.DrainedSettleMotion())) return false;
  if (run.StopRequested()) return true;
  // 2. Undrained, the measured model: the drained fluid changes the fluctuations
  // (CLM chi_f by a third at J = 1e-3, docs/physics.md), so the state it made must
  // relax under the paper's drag before anything is sampled.
  const double undrained_strain = cfg.run.undrained_settle_time * run.units.gammadot;
  if (undrained_strain > 0 && !SettleFor(run, undrained_strain, run.MeasuredMotion())) return false;
  return true;
}

ShearSchedule MakeShearSchedule(const RunConfig& cfg, double gammadot) {
  ShearSchedule sc;
  sc.strain_cap = ShearStrainCap(cfg.run, gammadot);
  // At most ~100 checkpoints a run: each rewrites the whole (compressed) series, so a
  // checkpoint every strain made a 2000-strain run at J = 0.1 cost O(n^2) in zlib.
  sc.checkpoint_interval = std::max(cfg.run.checkpoint_every, sc.strain_cap / 100.0);
  sc.target_check_every = cfg.run.checkpoint_every > 0 ? sc.checkpoint_interval : 1.0;
  return sc;
}

ShearEnd Shear(RunContext& run) {
  const RunConfig& cfg = run.cfg;
  SystemState& s = run.a.state;
  LoopCounters& c = run.a.counters;
  const MotionParams mp = run.MeasuredMotion();
  const double dt_stable = IntegratorTimeStep(cfg, run.min_zeta);
  const bool adaptive = cfg.run.integrator == Integrator::kAdaptive;
  if (cfg.run.integrator == Integrator::kRkc) run.rkc.emplace(MakeRkc1(cfg.run.rkc_stages, cfg.run.rkc_damping));
  run.fp.store_normals = run.rkc.has_value();  // the spring-rate pass reads them
  // Progress and the stop flag every ~1024 force evaluations, whatever the integrator.
  const long progress_every = run.rkc ? std::max(1, 1024 / cfg.run.rkc_stages) : 1024;
  if (c.dt <= 0.0) c.dt = dt_stable;
  run.StartPhaseClock(c.strain);
  const ShearSchedule schedule = MakeShearSchedule(cfg, run.units.gammadot);
  // Kept in the counters (and so in checkpoints): a resumed run tests at the same strains.
  if (c.next_target_check < 0.0) c.next_target_check = std::max(cfg.run.transient, 0.0) + 2.0;

  // Large runs re-sort their disks by position every kDiskSortStrain (the first at
  // the shear's start, after the settling's diffusion). The strain of the next one
  // is in the counters, so a resumed run sorts at the same steps.
  const int sort_from_n = run.opt.sort_disks_from_n_for_tests > 0 ? run.opt.sort_disks_from_n_for_tests
                                                                  : kSortDisksFromN;
  const bool sorts_disks = s.n_free >= sort_from_n;
  if (sorts_disks && c.next_disk_sort < 0.0) c.next_disk_sort = c.strain;

  while (c.strain < schedule.strain_cap) {
    if (sorts_disks && c.strain >= c.next_disk_sort) {
      c.next_disk_sort = c.strain + kDiskSortStrain;
      ResortFreeDisks(s, run.list);
      ++c.list_builds;
    }
    if (cfg.run.checkpoint_every > 0 && c.strain >= c.next_checkpoint) {
      c.next_checkpoint += schedule.checkpoint_interval;
      run.WriteCheckpoint();
      // Rebuild here in every run so a resumed run, which must rebuild, is identical.
      run.list.Build(s);
      ++c.list_builds;
    }
    const bool measures = c.strain >= c.next_sample || c.strain >= c.next_snapshot;
    if (!run.BeginStep(mp, c.dt, measures) || ((c.step & 255) == 0 && !run.CheckParticles()))
      return {Termination::kBlowUp, run.blow_up};
    if (c.strain >= c.next_sample) {
      // Sampled at the first step start past each sampling point; a step longer
      // than run.sample_every (rkc at high J) skips the points it jumped, so the
      // sampling never shortens a step. Euler's steps are far shorter: one add.
      while (c.next_sample <= c.strain) c.next_sample += cfg.run.sample_every;
      run.Sample();
      if (!run.CheckParticles()) return {Termination::kBlowUp, run.blow_up};
    }
    if (c.strain >= c.next_snapshot) {
      c.next_snapshot += cfg.output.snapshot_every > 0 ? cfg.output.snapshot_every
                                                       : std::numeric_limits<double>::infinity();
      run.TakeSnapshot();
    }
    const double moved = run.FinishStep(mp, c.dt);
    if (moved < 0.0) return {Termination::kBlowUp, run.blow_up};
    ++c.step;
    c.time += c.dt;
    c.strain += run.units.gammadot * c.dt;
    if (adaptive) {
      // Bounded by the stability limit and by a maximum non-affine displacement.
      const double speed = moved / c.dt;
      c.dt = speed > 0 ? std::min(dt_stable, cfg.run.max_displacement / speed) : dt_stable;
    }
    // The target test comes before the stop test so that an interrupted step has
    // done all its work when the checkpoint is written.
    if (cfg.run.target_rel_error > 0 && c.strain >= c.next_target_check) {
      c.next_target_check += schedule.target_check_every;
      if (auto reason = TargetErrorReached(cfg.run, run.a.series, c.strain, run.units.gammadot)) {
        run.Report(Phase::kShear, c.strain, schedule.strain_cap, c.step, true);
        return {Termination::kTargetErrorReached, *reason};
      }
    }
    if (c.step % progress_every == 0) {
      run.Report(Phase::kShear, c.strain, schedule.strain_cap, c.step);
      if (run.StopRequested()) {
        run.WriteCheckpoint();
        return {Termination::kInterrupted, "interrupted by a signal; the checkpoint was written"};
      }
    }
  }
  run.Report(Phase::kShear, c.strain, schedule.strain_cap, c.step, true);
  return {Termination::kCompleted, schedule.strain_cap < cfg.run.strain ? "run.max_time reached" : ""};
}

}  // namespace dst
