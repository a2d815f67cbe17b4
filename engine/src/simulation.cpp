#include "dst/engine/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>

#include <sys/resource.h>

#include <fmt/format.h>

#include "dst/engine/dynamics.hpp"
#include "dst/engine/measure.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "dst/engine/packing.hpp"
#include "dst/engine/rkc.hpp"
#include "dst/engine/statistics.hpp"
#include "dst/version.hpp"

namespace dst {

const char* ToString(Phase p) {
  switch (p) {
    case Phase::kCompaction: return "compaction";
    case Phase::kSettling: return "settling";
    case Phase::kShear: return "shear";
  }
  return "?";
}

Units DeriveUnits(const RunConfig& c) {
  Units u;
  if (c.control.mode == ControlMode::kPressure) {
    // P = 1, eta0 = 1, d = 1: gammadot = J, k_n = k_n/P, f_cl = f_cl/(P d).
    u.pressure = 1.0;
    u.gammadot = c.control.J;
    u.kn = c.contact.kn;
    u.fcl = c.friction.fcl;
  } else {
    // f_cl = 1 is the force unit: gammadot = gammadot eta0 d / f_cl, k_n in f_cl/d.
    u.pressure = 0.0;
    u.gammadot = c.control.rate;
    u.kn = c.contact.kn;
    u.fcl = 1.0;
  }
  u.kt = c.contact.kt_over_kn * u.kn;
  return u;
}

double StableTimeStep(const RunConfig& config, double min_zeta) {
  return config.run.dt_factor * min_zeta / DeriveUnits(config).kn;
}

double IntegratorTimeStep(const RunConfig& config, double min_zeta) {
  if (config.run.integrator != Integrator::kRkc) return StableTimeStep(config, min_zeta);
  const RkcCoefficients c = MakeRkc1(config.run.rkc_stages, config.run.rkc_damping);
  return 0.5 * c.beta * StableTimeStep(config, min_zeta);
}

namespace {
// TransientOverlapBound = max(max_overlap, min(kFactor * max_overlap, kCap)); the
// blow-up message names the same two numbers.
constexpr double kTransientOverlapFactor = 3.0;
constexpr double kTransientOverlapCap = 0.5;
}  // namespace

double TransientOverlapBound(const RunSettings& run) {
  return std::max(run.max_overlap, std::min(kTransientOverlapFactor * run.max_overlap, kTransientOverlapCap));
}

MotionParams MeasuredShearMotion(const RunConfig& config, const SystemState& s) {
  const Units units = DeriveUnits(config);
  MotionParams mp;
  mp.gammadot = units.gammadot;
  mp.drained = false;  // the paper: drag relative to V^a = gammadot y x, nothing else
  if (config.control.mode == ControlMode::kPressure) {
    mp.wall = WallMotion::kPressureLoad;
    mp.load = units.pressure * s.lx;
    double zeta_wall = 0.0;
    for (int k = s.first_top(); k < s.total(); ++k) zeta_wall += s.p.zeta[k];
    mp.zeta_wall = zeta_wall;
  } else {
    mp.wall = WallMotion::kFixedGap;
  }
  return mp;
}

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kNotMeasured = std::numeric_limits<double>::quiet_NaN();

// CPU time of this process (user + system, every thread): the cost of a run on
// a shared machine, where wall time also counts the other processes.
double ProcessCpuSeconds() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return std::numeric_limits<double>::quiet_NaN();
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

// Observable names in /observables, in the order they are sampled.
constexpr const char* kObservables[] = {
    "phi", "eta", "mu", "sigma_xy", "pressure", "sigma_xx", "chi_f", "z", "sliding_fraction",
    "mean_overlap", "max_overlap", "velocity_slope", "wall_shear_stress", "wall_normal_stress",
    "gap", "chi_f_force"};

class Simulation {
 public:
  Simulation(const RunConfig& config, const Provenance& provenance, const RunOptions& options)
      : cfg_(config), opt_(options), units_(DeriveUnits(config)) {
    a_.provenance = provenance;
    if (a_.provenance.git_describe.empty()) a_.provenance.git_describe = kGitDescribe;
    a_.provenance.seed = config.system.seed;
    fp_.kn = units_.kn;
    fp_.kt = units_.kt;
    fp_.model = config.friction.model;
    fp_.mu = config.friction.mu;
    fp_.fcl = units_.fcl;
    fp_.threads = config.run.threads;
  }

  RunSummary Run();

 private:
  std::string Path(const char* name) const {
    return (std::filesystem::path(opt_.output_dir) / name).string();
  }
  bool TryResume();
  void StartFresh();
  void StartFromEarlierRun();
  // Both return false (with blow_up_ set) on a numerical fault.
  bool Compact();
  bool Settle();
  RunSummary Shear();
  // One force evaluation; returns false (and fills blow_up_) on a numerical fault.
  // keep_pair_forces: this step measures (band sample, snapshot), so list_.forces
  // must hold every pair's force; otherwise the fused kernel skips storing them.
  bool Forces(double dt, bool keep_pair_forces = false);
  // The integrator's seam in the measured shear. BeginStep evaluates the forces of
  // the state that starts the step (sampling and snapshots read them, with the
  // overlap checks); FinishStep advances to the next state and returns the
  // largest non-affine displacement of a free disk (or < 0 on a fault, with
  // blow_up_ set).
  bool BeginStep(const MotionParams& mp, double dt, bool measures);
  double FinishStep(const MotionParams& mp, double dt);
  // list_.forces for the current positions without advancing the contact history.
  void RefreshPairForces();
  bool CheckParticles();
  void Sample();
  void TakeSnapshot();
  void WriteCheckpoint();
  RunSummary Summarise(Termination t, const std::string& message);
  // Why a run that reached its end measured nothing (empty when it measured):
  // too few samples after the transient, or a central band that was empty.
  std::string NoMeasurementReason(std::size_t first) const;
  std::string EndingLimit() const;
  Estimate SteadyEstimate(const std::string& name, std::size_t first) const;
  Estimate SteadyRatio(const std::string& numerator, const std::string& denominator, std::size_t first) const;
  double SteadyDriftZ(const std::string& name, std::size_t first) const;
  std::size_t TransientSamples() const;
  void Report(Phase phase, double strain, double target, long step, bool force = false);
  bool StopRequested() const { return opt_.stop_requested && opt_.stop_requested->load(); }
  // The measured shear (the paper's model) and, drained, the settling device.
  MotionParams MeasuredMotion() const;
  MotionParams DrainedSettleMotion() const;
  bool SettleFor(double strain, const MotionParams& mp);
  double ZetaWall() const;

  RunConfig cfg_;
  RunOptions opt_;
  Units units_;
  RunArchive a_;
  NeighborList list_{0.3};
  ForceParams fp_;
  ForceStats last_stats_;
  std::optional<RkcStepper> rkc_;  // run.integrator: rkc
  std::string blow_up_;
  bool need_compaction_ = true;
  double liftoff_gap_ = std::numeric_limits<double>::infinity();
  double min_zeta_ = 0.0;
  // Where a fault happened: shear steps count in a_.counters; compaction and
  // settling count their own steps (the shear step counter is still 0 there).
  bool shearing_ = false;
  long phase_steps_ = 0;
  double phase_strain_ = 0.0;
  std::string Where() const {
    return shearing_ ? fmt::format("at step {}, strain {:.6g}", a_.counters.step, a_.counters.strain)
                     : fmt::format("at step {} of this phase (strain {:.6g} into it)", phase_steps_,
                                   phase_strain_);
  }
  std::string BoundName(double bound) const {
    return shearing_ ? fmt::format("run.max_overlap = {}", bound)
                     : fmt::format("{} (the bound before shearing, {:g} x run.max_overlap up to {:g})", bound,
                                   kTransientOverlapFactor, kTransientOverlapCap);
  }
  Clock::time_point session_start_ = Clock::now();
  double session_cpu_start_ = ProcessCpuSeconds();
  Clock::time_point last_report_{};
  double phase_start_seconds_ = 0.0;
  // Wall seconds of this run over all sessions (a checkpoint restarts session_start_).
  double ElapsedSeconds() const {
    return a_.counters.wall_seconds + std::chrono::duration<double>(Clock::now() - session_start_).count();
  }
  double phase_start_strain_ = 0.0;
};

double Simulation::ZetaWall() const {
  double z = 0.0;
  for (int k = a_.state.first_top(); k < a_.state.total(); ++k) z += a_.state.p.zeta[k];
  return z;
}

MotionParams Simulation::MeasuredMotion() const { return MeasuredShearMotion(cfg_, a_.state); }

MotionParams Simulation::DrainedSettleMotion() const {
  // A preparation device only: the fluid dilates with the gap, V^a_y =
  // (dh/dt)(y - y_bottom)/h, so the gap relaxes from the compacted to the sheared
  // density in ~1000 eta0/P instead of draining every disk through the fluid.
  MotionParams mp = MeasuredMotion();
  mp.drained = true;
  return mp;
}

void Simulation::Report(Phase phase, double strain, double target, long step, bool force) {
  if (!opt_.on_progress) return;
  const auto now = Clock::now();
  if (!force && std::chrono::duration<double>(now - last_report_).count() < opt_.progress_interval_seconds)
    return;
  last_report_ = now;
  Progress p;
  p.phase = phase;
  p.strain = strain;
  p.strain_target = target;
  p.step = step;
  p.elapsed_seconds = ElapsedSeconds();
  const double phase_seconds = p.elapsed_seconds - phase_start_seconds_;
  const double done = strain - phase_start_strain_;
  if (done > 0 && target > strain) p.eta_seconds = phase_seconds * (target - strain) / done;
  const auto& v = a_.series.values;
  if (auto it = v.find("phi"); it != v.end() && !it->second.empty()) p.phi = it->second.back();
  if (auto it = v.find("eta"); it != v.end() && !it->second.empty()) p.eta = it->second.back();
  opt_.on_progress(p);
}

bool Simulation::Forces(double dt, bool keep_pair_forces) {
  fp_.dt = dt;
  fp_.keep_pair_forces = keep_pair_forces;
  if (list_.NeedsRebuild(a_.state)) {
    list_.Build(a_.state);
    ++a_.counters.list_builds;
  }
  const double previous_max_overlap = last_stats_.max_rel_overlap;
  last_stats_ = ComputeContactForces(a_.state, list_, fp_);
  const double bound = shearing_ ? cfg_.run.max_overlap : TransientOverlapBound(cfg_.run);
  // !(x <= bound) also catches NaN.
  if (!(last_stats_.max_rel_overlap <= bound)) {
    // The overlaps depend on the positions only: a second, storing pass finds the
    // same worst pair (the history it advances is discarded with the failed run).
    if (!keep_pair_forces) RefreshPairForces();
    LocateWorstOverlap(list_, &last_stats_.worst_i, &last_stats_.worst_j);
    // Viscous collisions press disks with ~ zeta gammadot d: a stiffness small
    // against that is the cause, not the time step.
    const double viscous_stiffness = units_.kn / (TranslationalDrag(1.0) * units_.gammadot);
    if (viscous_stiffness < 100.0) {
      blow_up_ = fmt::format(
          "overlap {:.3g} of the pair diameter between disks {} and {} exceeds {} "
          "{}: the shear rate is too high for this stiffness "
          "(k_n/(zeta gammadot d) = {:.3g} < 100): lower control.J or raise contact.kn (now {})",
          last_stats_.max_rel_overlap, last_stats_.worst_i, last_stats_.worst_j, BoundName(bound),
          Where(), viscous_stiffness, cfg_.contact.kn);
      return false;
    }
    // A time step past the stability limit makes the overlaps oscillate and grow by
    // a large factor a step; a load the springs cannot carry raises them smoothly
    // (the worst overlap changing by under 1 % a step).
    const double change = std::abs(last_stats_.max_rel_overlap - previous_max_overlap);
    if (previous_max_overlap > 0.0 && change < 0.01 * last_stats_.max_rel_overlap) {
      blow_up_ = fmt::format(
          "overlap {:.3g} of the pair diameter between disks {} and {} exceeds {} "
          "{}: it rose smoothly ({:.3g} a step before), so the time step is not the cause: the disks "
          "are too soft for the load (raise contact.kn, now {}) or run.max_overlap (now {}) is too tight for it",
          last_stats_.max_rel_overlap, last_stats_.worst_i, last_stats_.worst_j, BoundName(bound),
          Where(), previous_max_overlap, cfg_.contact.kn, cfg_.run.max_overlap);
      return false;
    }
    blow_up_ = fmt::format(
        "overlap {:.3g} of the pair diameter between disks {} and {} exceeds {} "
        "{}: the time step is too large for this stiffness (lower "
        "run.dt_factor, now {}) or the disks are too soft for the load (raise contact.kn, now {})",
        last_stats_.max_rel_overlap, last_stats_.worst_i, last_stats_.worst_j, BoundName(bound),
        Where(), cfg_.run.dt_factor, cfg_.contact.kn);
    return false;
  }
  return true;
}

bool Simulation::BeginStep(const MotionParams& mp, double dt, bool measures) {
  if (!rkc_) return Forces(dt, measures);
  // The springs are part of rkc's state: this evaluation projects them (dt = 0).
  if (!Forces(0.0, measures)) return false;
  ComputeVelocities(a_.state, mp);
  rkc_->BeginStep(a_.state, list_);
  return true;
}

double Simulation::FinishStep(const MotionParams& mp, double dt) {
  if (!rkc_) return AdvanceEuler(a_.state, mp, dt);
  std::string why;
  if (!rkc_->FinishStep(a_.state, list_, fp_, mp, dt, 0.25 * list_.skin(), &why)) {
    blow_up_ = why + " " + Where();
    return -1.0;
  }
  return rkc_->last_max_move();
}

void Simulation::RefreshPairForces() {
  const std::vector<double> xi_x = list_.xi_x, xi_y = list_.xi_y;
  fp_.keep_pair_forces = true;
  ComputeContactForces(a_.state, list_, fp_);
  list_.xi_x = xi_x;
  list_.xi_y = xi_y;
}

bool Simulation::CheckParticles() {
  const SystemState& s = a_.state;
  if (!std::isfinite(s.y_top) || !std::isfinite(s.v_top)) {
    blow_up_ = fmt::format("the top wall position became {} {}: lower run.dt_factor",
                           s.y_top, Where());
    return false;
  }
  for (int k = 0; k < s.n_free; ++k) {
    const double y = s.p.y[k];
    if (!std::isfinite(s.p.x[k]) || !std::isfinite(y)) {
      blow_up_ = fmt::format("disk {} has a non-finite position {}: lower run.dt_factor",
                             k, Where());
      return false;
    }
    if (y < s.y_bottom - s.wall_radius_bottom || y > s.y_top + s.wall_radius_top) {
      blow_up_ = fmt::format(
          "disk {} escaped through the {} wall {}: the disks are too soft "
          "for the load (raise contact.kn, now {}) or the time step too large (run.dt_factor {})",
          k, y < s.y_bottom ? "bottom" : "top", Where(),
          cfg_.contact.kn, cfg_.run.dt_factor);
      return false;
    }
  }
  if (s.gap() > liftoff_gap_) {
    blow_up_ = fmt::format(
        "the top wall lifted off (gap {:.4g} d, global area fraction {:.3f} < 0.15) {}: J = {} is too large for a confined dense suspension; lower control.J",
        s.gap(), s.global_phi(), Where(), cfg_.control.J);
    return false;
  }
  return true;
}

bool Simulation::TryResume() {
  const std::string path = Path("checkpoint.h5");
  if (!opt_.resume || !std::filesystem::exists(path)) return false;
  RunArchive saved = ReadRunArchive(path);
  if (saved.provenance.config_hash != a_.provenance.config_hash)
    throw std::runtime_error(fmt::format(
        "{} belongs to another configuration (hash {} vs {}): remove it or choose another output folder",
        path, saved.provenance.config_hash, a_.provenance.config_hash));
  const Provenance keep = a_.provenance;
  a_ = std::move(saved);
  a_.provenance.command_line = keep.command_line;
  a_.provenance.git_describe = keep.git_describe;
  a_.has_summary = false;
  // A checkpoint written by a build that sampled fewer observables: the missing
  // ones are unknown (NaN) before the resume, so their averages are NaN too.
  for (const char* name : kObservables)
    if (!a_.series.values.count(name))
      a_.series.values[name].assign(a_.series.size(), std::numeric_limits<double>::quiet_NaN());
  AssignDrag(a_.state);  // derived from the radii, so not stored
  list_.Build(a_.state);
  list_.SetHistory(a_.history.i, a_.history.j, a_.history.xi_x, a_.history.xi_y);
  need_compaction_ = false;
  return true;
}

void Simulation::StartFresh() {
  a_.state = CreateRandomPacking(cfg_);
  list_.Build(a_.state);
  need_compaction_ = true;
}

void Simulation::StartFromEarlierRun() {
  RunArchive earlier = ReadRunArchive(cfg_.initial.from);
  const SystemState& e = earlier.state;
  if (e.n_free != cfg_.system.n || std::abs(e.lx - cfg_.system.lx) > 1e-12)
    throw std::runtime_error(fmt::format(
        "initial.from: {} has n = {}, lx = {}, but this run has system.n = {}, system.lx = {}",
        cfg_.initial.from, e.n_free, e.lx, cfg_.system.n, cfg_.system.lx));
  a_.state = earlier.state;
  // Only the geometry and the contact history carry over; velocities, friction
  // coefficients and drags follow this run's configuration.
  SystemState& s = a_.state;
  std::fill(s.p.vx.begin(), s.p.vx.end(), 0.0);
  std::fill(s.p.vy.begin(), s.p.vy.end(), 0.0);
  std::fill(s.p.omega.begin(), s.p.omega.end(), 0.0);
  s.v_top = 0.0;
  AssignDrag(s);
  AssignFriction(s, cfg_);
  list_.Build(s);
  list_.SetHistory(earlier.history.i, earlier.history.j, earlier.history.xi_x, earlier.history.xi_y);
  if (cfg_.control.mode == ControlMode::kVolume) {
    const double target_gap =
        s.free_area / (s.lx * cfg_.control.phi) + s.wall_radius_bottom + s.wall_radius_top;
    if (std::abs(target_gap - s.gap()) > 1e-9) {
      need_compaction_ = true;  // move the wall to this run's phi
      return;
    }
  }
  need_compaction_ = false;
}

bool Simulation::Compact() {
  // Unsheared and drained, so the packing starts near the density it will shear at.
  SystemState& s = a_.state;
  MotionParams mp;
  mp.gammadot = 0.0;
  mp.drained = true;
  const double dt = StableTimeStep(cfg_, min_zeta_);
  const double zeta_wall = ZetaWall();
  phase_start_seconds_ = ElapsedSeconds();
  phase_start_strain_ = 0.0;
  // Stage 1 below switches friction off; every way out of Compact restores it.
  struct RestoreFriction {
    ForceParams& fp;
    FrictionModel model;
    ~RestoreFriction() { fp.model = model; }
  } restore{fp_, cfg_.friction.model};
  if (cfg_.control.mode == ControlMode::kPressure) {
    // Stage 1 falls under ten times the load (the free fall under P alone is slow:
    // the wall drains through its own drag); stage 2 relaxes under P itself.
    mp.wall = WallMotion::kPressureLoad;
    mp.zeta_wall = zeta_wall;
    for (const double load_factor : {10.0, 1.0}) {
      mp.load = load_factor * units_.pressure * s.lx;
      // Stage 1 is frictionless: under 10 P a CLM packing would be fully frictional,
      // store tangential springs at ten times the run's forces and (at high J) blow
      // up once sheared. Stage 2 relaxes under P with the run's own friction rule.
      fp_.model = load_factor > 1.0 ? FrictionModel::kFrictionless : cfg_.friction.model;
      phase_steps_ = 0;
      phase_strain_ = 0.0;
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
        if (!Forces(dt)) return false;
        AdvanceEuler(s, mp, dt);
        ++a_.counters.compaction_steps;
        ++phase_steps_;
        if (a_.counters.compaction_steps % 1000 == 0) {
          wall_force = 0.0;
          for (int k = s.first_top(); k < s.total(); ++k) wall_force += s.p.fy[k];
          const bool balanced = std::abs(wall_force - mp.load) < 0.05 * mp.load;
          const bool calm = std::abs(s.v_top) < 1e-2 * fall_speed;  // the settling phase does the rest
          calm_checks = (balanced && calm) ? calm_checks + 1 : 0;
          if (calm_checks >= 3) break;
          Report(Phase::kCompaction, s.gap(), 0.0, a_.counters.compaction_steps);
          if (StopRequested()) return true;
        }
      }
      if (calm_checks < 3) {
        blow_up_ = fmt::format(
            "compaction under {:g} P did not settle {}: after {:.3g} eta0/P (of that load) the wall force is {:.3g} of the "
            "load and the wall moves at {:.2g} of its free-fall speed; the disks jitter without a blow-up, "
            "as they do past the stability limit: lower run.dt_factor (now {})",
            load_factor, Where(), max_time * stage_pressure, wall_force / mp.load,
            s.v_top / fall_speed, cfg_.run.dt_factor);
        return false;
      }
    }
  } else {
    const double target_gap =
        s.free_area / (s.lx * cfg_.control.phi) + s.wall_radius_bottom + s.wall_radius_top;
    mp.wall = WallMotion::kConstantSpeed;
    mp.wall_speed = target_gap < s.gap() ? -0.05 : 0.05;
    while ((mp.wall_speed < 0) ? (s.gap() > target_gap) : (s.gap() < target_gap)) {
      if (!Forces(dt)) return false;
      AdvanceEuler(s, mp, dt);
      ++a_.counters.compaction_steps;
      if (a_.counters.compaction_steps % 2000 == 0) {
        Report(Phase::kCompaction, std::abs(s.gap() - target_gap), 0.0, a_.counters.compaction_steps);
        if (StopRequested()) return true;
      }
    }
    // Land the wall exactly on the target (a move below one step's travel).
    const double shift = s.y_bottom + target_gap - s.y_top;
    for (int k = s.first_top(); k < s.total(); ++k) s.p.y[k] += shift;
    s.y_top += shift;
    s.v_top = 0.0;
  }
  return true;
}

bool Simulation::SettleFor(double settle_strain, const MotionParams& mp) {
  SystemState& s = a_.state;
  const double dt = StableTimeStep(cfg_, min_zeta_);
  phase_start_seconds_ = ElapsedSeconds();
  phase_start_strain_ = 0.0;
  phase_steps_ = 0;
  for (double strain = 0.0; strain < settle_strain; strain += units_.gammadot * dt) {
    phase_strain_ = strain;
    if (!Forces(dt)) return false;
    AdvanceEuler(s, mp, dt);
    ++a_.counters.compaction_steps;
    if (++phase_steps_ % 2000 == 0) {
      Report(Phase::kSettling, strain, settle_strain, phase_steps_);
      if (StopRequested()) break;
    }
  }
  return CheckParticles();
}

bool Simulation::Settle() {
  if (cfg_.control.mode != ControlMode::kPressure) return true;
  // 1. Drained: the top wall moves at (F - P Lx)/zeta_w with zeta_w the sum of its
  // disks' drags, so the gap relaxes to its sheared value in ~1000 eta0/P whatever J
  // (measured at J = 0.1: the gap dilates from 24 to 33 d, 95 % of it within
  // 1000 eta0/P), i.e. 100 strain at J = 0.1 but 0.1 strain at J = 1e-4.
  const double drained_strain =
      std::max(cfg_.run.settle_strain, cfg_.run.settle_time * units_.gammadot);
  if (drained_strain > 0 && !SettleFor(drained_strain, DrainedSettleMotion())) return false;
  if (StopRequested()) return true;
  // 2. Undrained, the measured model: the drained fluid changes the fluctuations
  // (CLM chi_f by a third at J = 1e-3, docs/physics.md), so the state it made must
  // relax under the paper's drag before anything is sampled.
  const double undrained_strain = cfg_.run.undrained_settle_time * units_.gammadot;
  if (undrained_strain > 0 && !SettleFor(undrained_strain, MeasuredMotion())) return false;
  return true;
}

void Simulation::Sample() {
  const BandSample b = MeasureBand(a_.state, list_, units_.kn, cfg_.system.excluded_layers);
  Series& se = a_.series;
  se.step.push_back(a_.counters.step);
  se.time.push_back(a_.counters.time);
  se.strain.push_back(a_.counters.strain);
  const double gd = units_.gammadot;
  const double values[] = {b.phi,          b.sigma_xy / gd, b.sigma_yy > 0 ? b.sigma_xy / b.sigma_yy : 0.0,
                           b.sigma_xy,     b.sigma_yy,      b.sigma_xx,
                           b.chi_f,        b.z,             b.sliding,
                           b.mean_overlap, b.max_overlap,   b.velocity_slope / gd,
                           b.wall_shear,   b.wall_normal,   b.gap,
                           b.chi_f_force};
  static_assert(std::size(values) == std::size(kObservables));
  for (std::size_t k = 0; k < std::size(kObservables); ++k) se.values[kObservables[k]].push_back(values[k]);
  if (a_.velocity_profile_sum.empty()) {
    a_.velocity_profile_sum.assign(cfg_.output.velocity_bins, 0.0);
    a_.velocity_profile_count.assign(cfg_.output.velocity_bins, 0.0);
  }
  AccumulateVelocityProfile(a_.state, a_.velocity_profile_sum, a_.velocity_profile_count);
}

void Simulation::TakeSnapshot() {
  Snapshot sn;
  sn.step = a_.counters.step;
  sn.time = a_.counters.time;
  sn.strain = a_.counters.strain;
  sn.x = a_.state.p.x;
  sn.y = a_.state.p.y;
  sn.theta = a_.state.p.theta;
  sn.frictional_contacts = FrictionalContactCounts(a_.state, list_);
  a_.snapshots.push_back(std::move(sn));
}

void Simulation::WriteCheckpoint() {
  a_.history.i = list_.pi;
  a_.history.j = list_.pj;
  a_.history.xi_x = list_.xi_x;
  a_.history.xi_y = list_.xi_y;
  a_.counters.wall_seconds += std::chrono::duration<double>(Clock::now() - session_start_).count();
  session_start_ = Clock::now();
  const double cpu_now = ProcessCpuSeconds();
  a_.counters.cpu_seconds += cpu_now - session_cpu_start_;
  session_cpu_start_ = cpu_now;
  WriteRunArchive(Path("checkpoint.h5"), a_, /*with_checkpoint=*/true);
}

std::size_t Simulation::TransientSamples() const {
  const Series& se = a_.series;
  if (cfg_.run.transient >= 0) {
    return static_cast<std::size_t>(
        std::lower_bound(se.strain.begin(), se.strain.end(), cfg_.run.transient) - se.strain.begin());
  }
  // Detect it on the slowest observables, keeping the latest: eta, phi, chi_f and
  // the band pressure, which is where a gap not yet relaxed (a state left by the
  // drained settle, a wall still moving) shows first.
  std::size_t cut = 0;
  for (const char* name : {"eta", "phi", "chi_f", "pressure"})
    cut = std::max(cut, DetectTransientMser(se.values.at(name)));
  return cut;
}

double Simulation::SteadyDriftZ(const std::string& name, std::size_t first) const {
  const auto& v = a_.series.values.at(name);
  return HalvesDriftZ(std::vector<double>(v.begin() + std::min(first, v.size()), v.end()));
}

Estimate Simulation::SteadyRatio(const std::string& numerator, const std::string& denominator,
                                 std::size_t first) const {
  const auto& a = a_.series.values.at(numerator);
  const auto& b = a_.series.values.at(denominator);
  return RatioOfMeans(std::vector<double>(a.begin() + std::min(first, a.size()), a.end()),
                      std::vector<double>(b.begin() + std::min(first, b.size()), b.end()));
}

Estimate Simulation::SteadyEstimate(const std::string& name, std::size_t first) const {
  const auto& v = a_.series.values.at(name);
  return BlockAverage(std::vector<double>(v.begin() + std::min(first, v.size()), v.end()));
}

std::string Simulation::EndingLimit() const {
  const bool max_time_ends = cfg_.run.max_time > 0 && cfg_.run.max_time * units_.gammadot < cfg_.run.strain;
  return max_time_ends ? fmt::format("run.max_time = {} (strain {:.4g})", cfg_.run.max_time,
                                     cfg_.run.max_time * units_.gammadot)
                       : fmt::format("run.strain = {}", cfg_.run.strain);
}

std::string Simulation::NoMeasurementReason(std::size_t first) const {
  const Series& se = a_.series;
  const std::size_t averaged = se.size() - std::min(first, se.size());
  const std::string limit = EndingLimit();
  const std::string raise = limit.rfind("run.max_time", 0) == 0 ? "raise run.max_time" : "raise run.strain";
  if (se.size() == 0)
    return fmt::format("no measurement: {} ended the run before its first sample; {}", limit, raise);
  if (averaged < static_cast<std::size_t>(kMinMeasuredSamples)) {
    const std::string transient =
        cfg_.run.transient >= 0 ? fmt::format("run.transient = {}", cfg_.run.transient)
                                : fmt::format("the detected transient (to strain {:.4g})",
                                              first < se.size() ? se.strain[first] : se.strain.back());
    return fmt::format(
        "no measurement: {} ended the run with {} sample(s) after {}, fewer than the {} an error bar needs; {}, "
        "lower run.transient or lower run.sample_every (now {})",
        limit, averaged, transient, kMinMeasuredSamples, raise, cfg_.run.sample_every);
  }
  // MeasureBand measures nothing when the band between the excluded layers is
  // empty (CentralBand's height <= 0): its samples are exact zeros, not data.
  const auto& gap = se.values.at("gap");
  const double walls = a_.state.wall_radius_bottom + a_.state.wall_radius_top;
  std::size_t empty = 0;
  double smallest_gap = std::numeric_limits<double>::infinity();
  for (std::size_t k = first; k < gap.size(); ++k) {
    smallest_gap = std::min(smallest_gap, gap[k]);
    if (gap[k] - walls - 2.0 * cfg_.system.excluded_layers <= 0.0) ++empty;
  }
  if (empty > 0)
    return fmt::format(
        "no measurement: the central band was empty in {} of {} samples after the transient: "
        "system.excluded_layers = {} next to each wall leaves no band in a gap of {:.4g} d (the smallest seen); "
        "lower system.excluded_layers below {:.4g}",
        empty, averaged, cfg_.system.excluded_layers, smallest_gap, 0.5 * (smallest_gap - walls));
  return "";
}

RunSummary Simulation::Summarise(Termination t, const std::string& message) {
  RunSummary s;
  s.termination = t;
  s.message = message;
  const Series& se = a_.series;
  // A run that reached its end without measuring is not complete: it reports no number.
  if (t == Termination::kCompleted || t == Termination::kTargetErrorReached) {
    const std::string why = NoMeasurementReason(se.size() > 0 ? TransientSamples() : 0);
    if (!why.empty()) {
      s = Summarise(Termination::kNoMeasurement, why);
      for (const auto& f : kSummaryEstimates) s.*f.member = {kNotMeasured, kNotMeasured, false};
      for (double RunSummary::*member : {&RunSummary::velocity_slope, &RunSummary::mean_overlap,
                                         &RunSummary::max_overlap, &RunSummary::phi_drift_z,
                                         &RunSummary::eta_drift_z})
        s.*member = kNotMeasured;
      if (cfg_.control.mode == ControlMode::kVolume) s.J = s.fcl_pd = kNotMeasured;
      return s;
    }
  }
  if (se.size() > 0) {
    const std::size_t first = TransientSamples();
    s.transient_detected = cfg_.run.transient < 0;
    s.transient_strain = first < se.size() ? se.strain[first] : se.strain.back();
    s.samples = static_cast<long>(se.size() - std::min(first, se.size()));
    s.measured_time = (a_.counters.strain - s.transient_strain) / units_.gammadot;
    s.phi_drift_z = SteadyDriftZ("phi", first);
    s.eta_drift_z = SteadyDriftZ("eta", first);
    s.phi = SteadyEstimate("phi", first);
    s.eta = SteadyEstimate("eta", first);
    // mu = <sigma_xy>/<sigma_yy>, not the mean of per-sample ratios: the band's
    // sigma_yy fluctuates by ~0.9 P around P near jamming (minimum 0.08 P), and the
    // mean of ratios then fell 15 % below the ratio of means (docs/physics.md).
    s.mu = SteadyRatio("sigma_xy", "pressure", first);
    s.chi_f = SteadyEstimate("chi_f", first);
    s.chi_f_force = SteadyEstimate("chi_f_force", first);
    s.z = SteadyEstimate("z", first);
    s.sigma_xy = SteadyEstimate("sigma_xy", first);
    Estimate p = SteadyEstimate("pressure", first);
    s.pressure = p;
    s.velocity_slope = SteadyEstimate("velocity_slope", first).value;
    s.mean_overlap = SteadyEstimate("mean_overlap", first).value;
    const auto& mo = se.values.at("max_overlap");
    s.max_overlap = first < mo.size() ? *std::max_element(mo.begin() + first, mo.end()) : 0.0;
  }
  s.gammadot = units_.gammadot;
  if (cfg_.control.mode == ControlMode::kPressure) {
    s.J = cfg_.control.J;
    s.fcl_pd = cfg_.friction.fcl;
    s.rate = cfg_.friction.fcl > 0 ? cfg_.control.J / cfg_.friction.fcl
                                   : std::numeric_limits<double>::infinity();
  } else {
    // Volume control measures the pressure: J and f_cl/(P d) follow from it.
    s.rate = cfg_.control.rate;
    s.J = s.pressure.value > 0 ? units_.gammadot / s.pressure.value : 0.0;
    s.fcl_pd = s.pressure.value > 0 ? units_.fcl / s.pressure.value : 0.0;
  }
  s.strain = a_.counters.strain;
  s.steps = a_.counters.step;
  s.dt = a_.counters.dt;
  s.wall_seconds =
      a_.counters.wall_seconds + std::chrono::duration<double>(Clock::now() - session_start_).count();
  s.cpu_seconds = a_.counters.cpu_seconds + (ProcessCpuSeconds() - session_cpu_start_);
  return s;
}

RunSummary Simulation::Shear() {
  SystemState& s = a_.state;
  LoopCounters& c = a_.counters;
  const MotionParams mp = MeasuredMotion();
  const double dt_stable = IntegratorTimeStep(cfg_, min_zeta_);
  const bool adaptive = cfg_.run.integrator == Integrator::kAdaptive;
  if (cfg_.run.integrator == Integrator::kRkc)
    rkc_.emplace(MakeRkc1(cfg_.run.rkc_stages, cfg_.run.rkc_damping));
  // Progress and the stop flag every ~1024 force evaluations, whatever the integrator.
  const long progress_every = rkc_ ? std::max(1, 1024 / cfg_.run.rkc_stages) : 1024;
  if (c.dt <= 0.0) c.dt = dt_stable;
  phase_start_seconds_ = ElapsedSeconds();
  phase_start_strain_ = c.strain;
  // run.strain, or run.max_time sheared if that comes first.
  const double strain_cap = cfg_.run.max_time > 0
                                ? std::min(cfg_.run.strain, cfg_.run.max_time * units_.gammadot)
                                : cfg_.run.strain;
  // At most ~100 checkpoints a run: each rewrites the whole (compressed) series, so a
  // checkpoint every strain made a 2000-strain run at J = 0.1 cost O(n^2) in zlib.
  const double checkpoint_interval = std::max(cfg_.run.checkpoint_every, strain_cap / 100.0);
  const double target_check_every = cfg_.run.checkpoint_every > 0 ? checkpoint_interval : 1.0;
  // Kept in the counters (and so in checkpoints): a resumed run tests at the same strains.
  if (c.next_target_check < 0.0) c.next_target_check = std::max(cfg_.run.transient, 0.0) + 2.0;

  while (c.strain < strain_cap) {
    if (cfg_.run.checkpoint_every > 0 && c.strain >= c.next_checkpoint) {
      c.next_checkpoint += checkpoint_interval;
      WriteCheckpoint();
      // Rebuild here in every run so a resumed run, which must rebuild, is identical.
      list_.Build(s);
      ++c.list_builds;
    }
    const bool measures = c.strain >= c.next_sample || c.strain >= c.next_snapshot;
    if (!BeginStep(mp, c.dt, measures) || ((c.step & 255) == 0 && !CheckParticles()))
      return Summarise(Termination::kBlowUp, blow_up_);
    if (c.strain >= c.next_sample) {
      c.next_sample += cfg_.run.sample_every;
      Sample();
      if (!CheckParticles()) return Summarise(Termination::kBlowUp, blow_up_);
    }
    if (c.strain >= c.next_snapshot) {
      c.next_snapshot += cfg_.output.snapshot_every > 0 ? cfg_.output.snapshot_every
                                                         : std::numeric_limits<double>::infinity();
      TakeSnapshot();
    }
    const double moved = FinishStep(mp, c.dt);
    if (moved < 0.0) return Summarise(Termination::kBlowUp, blow_up_);
    ++c.step;
    c.time += c.dt;
    c.strain += units_.gammadot * c.dt;
    if (adaptive) {
      // Bounded by the stability limit and by a maximum non-affine displacement.
      const double speed = moved / c.dt;
      c.dt = speed > 0 ? std::min(dt_stable, cfg_.run.max_displacement / speed) : dt_stable;
    }
    // The target test comes before the stop test so that an interrupted step has
    // done all its work when the checkpoint is written.
    if (cfg_.run.target_rel_error > 0 && c.strain >= c.next_target_check) {
      c.next_target_check += target_check_every;
      const std::size_t first = TransientSamples();
      const Estimate eta = SteadyEstimate("eta", first), phi = SteadyEstimate("phi", first);
      const double first_strain = first < a_.series.size() ? a_.series.strain[first] : c.strain;
      const double measured_time = (c.strain - first_strain) / units_.gammadot;
      // An error estimate that has not converged is a lower bound: stopping on it
      // is how short runs came to claim phi errors 20x too small (results/error_bars/).
      // A converged error still says nothing of a drift, so the halves must agree too
      // (kMaxDriftZ standard errors): at J = 0.03 runs stopped while phi still fell by
      // 0.006 and re-ran 3-4 errors away.
      constexpr double kMaxDriftZ = 2.0;
      if (measured_time >= cfg_.run.min_measure_time && eta.converged && phi.converged &&
          SteadyDriftZ("eta", first) < kMaxDriftZ && SteadyDriftZ("phi", first) < kMaxDriftZ &&
          eta.err < cfg_.run.target_rel_error * std::abs(eta.value) &&
          phi.err < cfg_.run.target_phi_error) {
        Report(Phase::kShear, c.strain, strain_cap, c.step, true);
        return Summarise(Termination::kTargetErrorReached,
                         fmt::format("eta error below {} of eta and phi error below {} (both converged, "
                                     "halves agree), after {:.0f} of averaging",
                                     cfg_.run.target_rel_error, cfg_.run.target_phi_error, measured_time));
      }
    }
    if (c.step % progress_every == 0) {
      Report(Phase::kShear, c.strain, strain_cap, c.step);
      if (StopRequested()) {
        WriteCheckpoint();
        return Summarise(Termination::kInterrupted, "interrupted by a signal; the checkpoint was written");
      }
    }
  }
  Report(Phase::kShear, c.strain, strain_cap, c.step, true);
  return Summarise(Termination::kCompleted, strain_cap < cfg_.run.strain ? "run.max_time reached" : "");
}

RunSummary Simulation::Run() {
  std::filesystem::create_directories(opt_.output_dir);
  const std::string final_path = Path("run.h5");
  // A finished run for the same configuration is not run again.
  if (std::filesystem::exists(final_path)) {
    Provenance prov;
    std::string why;
    if (IsRunFile(final_path, &why)) {
      RunSummary done = ReadRunSummary(final_path, &prov);
      if (prov.config_hash == a_.provenance.config_hash &&
          (done.termination == Termination::kCompleted ||
           done.termination == Termination::kTargetErrorReached))
        return done;
    }
  }
  const bool resumed = TryResume();
  if (!resumed) {
    if (cfg_.initial.from.empty()) StartFresh(); else StartFromEarlierRun();
  }
  min_zeta_ = std::numeric_limits<double>::infinity();
  for (int k = 0; k < a_.state.n_free; ++k) min_zeta_ = std::min(min_zeta_, a_.state.p.zeta[k]);
  // Walls lift off when the global area fraction falls below 0.15: no dense
  // suspension is left to measure.
  liftoff_gap_ = a_.state.free_area / (a_.state.lx * kLiftoffAreaFraction) + a_.state.wall_radius_bottom +
                 a_.state.wall_radius_top;
  if (!resumed) {
    if (need_compaction_ && !Compact())
      return Summarise(Termination::kBlowUp, "during compaction: " + blow_up_);
    if (StopRequested())
      return Summarise(Termination::kInterrupted, "interrupted during compaction; nothing was saved");
    if (!Settle()) return Summarise(Termination::kBlowUp, "during settling: " + blow_up_);
    if (StopRequested())
      return Summarise(Termination::kInterrupted, "interrupted during settling; nothing was saved");
    a_.counters.dt = 0.0;
  }
  shearing_ = true;
  RunSummary summary = Shear();
  if (summary.termination == Termination::kCompleted ||
      summary.termination == Termination::kTargetErrorReached) {
    // The final state, with its own contact counts, closes the trajectory.
    if (a_.snapshots.empty() || a_.snapshots.back().step != a_.counters.step) {
      RefreshPairForces();
      TakeSnapshot();
    }
    a_.history.i = list_.pi;
    a_.history.j = list_.pj;
    a_.history.xi_x = list_.xi_x;
    a_.history.xi_y = list_.xi_y;
    a_.summary = summary;
    a_.has_summary = true;
    WriteRunArchive(final_path, a_, /*with_checkpoint=*/true);
    std::error_code ignored;
    std::filesystem::remove(Path("checkpoint.h5"), ignored);
  }
  return summary;
}

}  // namespace

RunSummary RunSimulation(const RunConfig& config, const Provenance& provenance,
                         const RunOptions& options) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument("invalid configuration: " + why);
  Simulation sim(config, provenance, options);
  return sim.Run();
}

}  // namespace dst
