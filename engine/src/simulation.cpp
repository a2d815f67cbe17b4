#include "dst/engine/simulation.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "dst/engine/end_state.hpp"
#include "dst/engine/memory_estimate.hpp"
#include "phases.hpp"
#include "run_context.hpp"
#include "sampler.hpp"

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
    u.critical_load = c.friction.fcl;
  } else {
    // f_cl = 1 is the force unit: gammadot = gammadot eta0 d / f_cl, k_n in f_cl/d.
    u.pressure = 0.0;
    u.gammadot = c.control.rate;
    u.kn = c.contact.kn;
    u.critical_load = 1.0;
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

MotionParams MeasuredShearMotion(const RunConfig& config, const SystemState& s) {
  const Units units = DeriveUnits(config);
  MotionParams mp;
  mp.gammadot = units.gammadot;
  mp.drained = false;  // the paper: drag relative to V^a = gammadot y x, nothing else
  if (config.control.mode == ControlMode::kPressure) {
    mp.wall = WallMotion::kPressureLoad;
    mp.load = units.pressure * s.lx;
    mp.zeta_wall = s.top_wall_drag();
  } else {
    mp.wall = WallMotion::kFixedGap;
  }
  return mp;
}


namespace {

constexpr double kNotMeasured = std::numeric_limits<double>::quiet_NaN();

// One run: the phases in order (phases.hpp) on a shared RunContext, then the
// summary and the run file.
class Simulation {
 public:
  Simulation(const RunConfig& config, const Provenance& provenance, const RunOptions& options)
      : ctx_(config, provenance, options) {}

  RunSummary Run();

 private:
  RunSummary Summarise(Termination t, const std::string& message);
  // Why a run that reached its end measured nothing (empty when it measured):
  // too few samples after the transient, or a central band that was empty.
  std::string NoMeasurementReason(std::size_t first) const;
  std::string EndingLimit() const;
  // The sampler's estimates (sampler.hpp) over this run's series.
  std::size_t TransientSamples() const { return dst::TransientSamples(a_.series, cfg_.run.transient); }
  Estimate SteadyEstimate(const std::string& name, std::size_t first) const {
    return dst::SteadyEstimate(a_.series, name, first);
  }
  Estimate SteadyRatio(const std::string& numerator, const std::string& denominator, std::size_t first) const {
    return dst::SteadyRatio(a_.series, numerator, denominator, first);
  }
  double SteadyDriftZ(const std::string& name, std::size_t first) const {
    return dst::SteadyDriftZ(a_.series, name, first);
  }

  RunContext ctx_;
  const RunConfig& cfg_ = ctx_.cfg;
  const Units& units_ = ctx_.units;
  RunArchive& a_ = ctx_.a;
};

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
    s.fcl_pd = s.pressure.value > 0 ? units_.critical_load / s.pressure.value : 0.0;
  }
  s.strain = a_.counters.strain;
  s.steps = a_.counters.step;
  s.dt = a_.counters.dt;
  s.wall_seconds = ctx_.clock.WallSeconds(a_.counters);
  s.cpu_seconds = ctx_.clock.CpuSeconds(a_.counters);
  return s;
}

RunSummary Simulation::Run() {
  std::filesystem::create_directories(ctx_.opt.output_dir);
  const std::string final_path = ctx_.Path("run.h5");
  // A finished run for the same configuration is not run again.
  if (std::filesystem::exists(final_path)) {
    Provenance prov;
    std::string why;
    if (IsRunFile(final_path, &why)) {
      RunSummary done = ReadRunSummary(final_path, &prov);
      if (prov.config_hash == a_.provenance.config_hash &&
          (done.termination == Termination::kCompleted ||
           done.termination == Termination::kTargetErrorReached)) {
        // A run killed between publishing run.h5 and its end state: finish the
        // hand-over here, as the straight run would have (end state, no checkpoint).
        // A run file of an older dst without /checkpoint cannot give one: the
        // finished summary still stands, as it did before end states existed.
        if (!std::filesystem::exists(ctx_.Path(kEndStateFileName)) && HoldsEndState(final_path, nullptr)) {
          EndState end = ReadEndState(final_path);
          end.control_mode = cfg_.control.mode;
          WriteEndState(ctx_.Path(kEndStateFileName), end);
        }
        std::error_code ignored;
        std::filesystem::remove(ctx_.Path("checkpoint.h5"), ignored);
        return done;
      }
    }
  }
  bool resumed = ctx_.TryResume();
  double continued_from_strain = -1.0;
  if (!resumed && ctx_.TryContinue()) {
    resumed = true;
    continued_from_strain = a_.counters.strain;
  }
  if (!resumed) {
    if (cfg_.initial.from.empty()) StartFresh(ctx_); else StartFromEarlierRun(ctx_);
  }
  ctx_.DeriveStateBounds();
  if (!resumed) {
    if (ctx_.need_compaction && !Compact(ctx_))
      return Summarise(Termination::kBlowUp, "during compaction: " + ctx_.blow_up);
    if (ctx_.StopRequested())
      return Summarise(Termination::kInterrupted, "interrupted during compaction; nothing was saved");
    if (!Settle(ctx_)) return Summarise(Termination::kBlowUp, "during settling: " + ctx_.blow_up);
    if (ctx_.StopRequested())
      return Summarise(Termination::kInterrupted, "interrupted during settling; nothing was saved");
    a_.counters.dt = 0.0;
  }
  ctx_.site.shearing = true;
  const ShearEnd end = Shear(ctx_);
  RunSummary summary = Summarise(end.termination, end.message);
  summary.continued_from_strain = continued_from_strain;
  if (summary.termination == Termination::kCompleted ||
      summary.termination == Termination::kTargetErrorReached) {
    // The final state, with its own contact counts, closes the trajectory.
    if (a_.snapshots.empty() || a_.snapshots.back().step != a_.counters.step) {
      ctx_.RefreshPairForces();
      ctx_.TakeSnapshot();
    }
    CopyContactHistory(ctx_.list, &a_.history);
    a_.summary = summary;
    a_.has_summary = true;
    WriteRunArchive(final_path, a_, /*with_checkpoint=*/true);
    // Beside it, the final state alone (~70 KB): a results folder commits it, so a
    // warm start from this run needs no run.h5. Written after run.h5, so an end
    // state never stands for a run that did not finish.
    WriteEndState(ctx_.Path(kEndStateFileName), EndStateOf(a_));
    std::error_code ignored;
    std::filesystem::remove(ctx_.Path("checkpoint.h5"), ignored);
  }
  return summary;
}

}  // namespace

RunSummary RunSimulation(const RunConfig& config, const Provenance& provenance,
                         const RunOptions& options) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument("invalid configuration: " + why);
  if (!FitsInMemory(config, PhysicalMemoryBytes(), &why)) throw std::invalid_argument("invalid configuration: " + why);
  Simulation sim(config, provenance, options);
  return sim.Run();
}

}  // namespace dst
