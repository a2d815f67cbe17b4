#include "summarise.hpp"

#include <algorithm>
#include <limits>

#include <fmt/format.h>

#include "sampler.hpp"

namespace dst {

namespace {

constexpr double kNotMeasured = std::numeric_limits<double>::quiet_NaN();

std::string EndingLimit(const RunConfig& config, const Units& units) {
  const bool max_time_ends = config.run.max_time > 0 && config.run.max_time * units.gammadot < config.run.strain;
  return max_time_ends ? fmt::format("run.max_time = {} (strain {:.4g})", config.run.max_time,
                                     config.run.max_time * units.gammadot)
                       : fmt::format("run.strain = {}", config.run.strain);
}

// Why a run that reached its end measured nothing (empty when it measured):
// too few samples after the transient, or a central band that was empty.
std::string NoMeasurementReason(const RunArchive& archive, const RunConfig& config, const Units& units, std::size_t first) {
  const Series& se = archive.series;
  const std::size_t averaged = se.size() - std::min(first, se.size());
  const std::string limit = EndingLimit(config, units);
  const std::string raise = limit.rfind("run.max_time", 0) == 0 ? "raise run.max_time" : "raise run.strain";
  if (se.size() == 0)
    return fmt::format("no measurement: {} ended the run before its first sample; {}", limit, raise);
  if (averaged < static_cast<std::size_t>(kMinMeasuredSamples)) {
    const std::string transient =
        config.run.transient >= 0 ? fmt::format("run.transient = {}", config.run.transient)
                                : fmt::format("the detected transient (to strain {:.4g})",
                                              first < se.size() ? se.strain[first] : se.strain.back());
    return fmt::format(
        "no measurement: {} ended the run with {} sample(s) after {}, fewer than the {} an error bar needs; {}, "
        "lower run.transient or lower run.sample_every (now {})",
        limit, averaged, transient, kMinMeasuredSamples, raise, config.run.sample_every);
  }
  // MeasureBand measures nothing when the band between the excluded layers is
  // empty (CentralBand's height <= 0): its samples are exact zeros, not data.
  const auto& gap = se.values.at("gap");
  const double walls = archive.state.wall_radius_bottom + archive.state.wall_radius_top;
  std::size_t empty = 0;
  double smallest_gap = std::numeric_limits<double>::infinity();
  for (std::size_t k = first; k < gap.size(); ++k) {
    smallest_gap = std::min(smallest_gap, gap[k]);
    if (gap[k] - walls - 2.0 * config.system.excluded_layers <= 0.0) ++empty;
  }
  if (empty > 0)
    return fmt::format(
        "no measurement: the central band was empty in {} of {} samples after the transient: "
        "system.excluded_layers = {} next to each wall leaves no band in a gap of {:.4g} d (the smallest seen); "
        "lower system.excluded_layers below {:.4g}",
        empty, averaged, config.system.excluded_layers, smallest_gap, 0.5 * (smallest_gap - walls));
  return "";
}

}  // namespace

RunSummary SummariseArchive(const RunArchive& archive, const RunConfig& config, const Units& units, Termination t,
                            const std::string& message, double wall_seconds, double cpu_seconds) {
  // The sampler's estimates (sampler.hpp) over this run's series.
  const auto TransientSamples = [&] { return dst::TransientSamples(archive.series, config.run.transient); };
  const auto SteadyEstimate = [&](const std::string& name, std::size_t first) {
    return dst::SteadyEstimate(archive.series, name, first);
  };
  const auto SteadyRatio = [&](const std::string& numerator, const std::string& denominator, std::size_t first) {
    return dst::SteadyRatio(archive.series, numerator, denominator, first);
  };
  const auto SteadyDriftZ = [&](const std::string& name, std::size_t first) {
    return dst::SteadyDriftZ(archive.series, name, first);
  };
  RunSummary s;
  s.termination = t;
  s.message = message;
  const Series& se = archive.series;
  // A run that reached its end without measuring is not complete: it reports no number.
  if (t == Termination::kCompleted || t == Termination::kTargetErrorReached) {
    const std::string why = NoMeasurementReason(archive, config, units, se.size() > 0 ? TransientSamples() : 0);
    if (!why.empty()) {
      s = SummariseArchive(archive, config, units, Termination::kNoMeasurement, why, wall_seconds, cpu_seconds);
      for (const auto& f : kSummaryEstimates) s.*f.member = {kNotMeasured, kNotMeasured, false};
      for (double RunSummary::*member : {&RunSummary::velocity_slope, &RunSummary::mean_overlap,
                                         &RunSummary::max_overlap, &RunSummary::phi_drift_z,
                                         &RunSummary::eta_drift_z})
        s.*member = kNotMeasured;
      if (config.control.mode == ControlMode::kVolume) s.J = s.fcl_pd = kNotMeasured;
      return s;
    }
  }
  if (se.size() > 0) {
    const std::size_t first = TransientSamples();
    s.transient_detected = config.run.transient < 0;
    s.transient_strain = first < se.size() ? se.strain[first] : se.strain.back();
    s.samples = static_cast<long>(se.size() - std::min(first, se.size()));
    s.measured_time = (archive.counters.strain - s.transient_strain) / units.gammadot;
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
  s.gammadot = units.gammadot;
  if (config.control.mode == ControlMode::kPressure) {
    s.J = config.control.J;
    s.fcl_pd = config.friction.fcl;
    s.rate = config.friction.fcl > 0 ? config.control.J / config.friction.fcl
                                   : std::numeric_limits<double>::infinity();
  } else {
    // Volume control measures the pressure: J and f_cl/(P d) follow from it.
    s.rate = config.control.rate;
    s.J = s.pressure.value > 0 ? units.gammadot / s.pressure.value : 0.0;
    s.fcl_pd = s.pressure.value > 0 ? units.critical_load / s.pressure.value : 0.0;
  }
  s.strain = archive.counters.strain;
  s.steps = archive.counters.step;
  s.dt = archive.counters.dt;
  s.wall_seconds = wall_seconds;
  s.cpu_seconds = cpu_seconds;
  return s;
}

RunSummary SummaryIfEndedNow(const RunArchive& checkpoint, const RunConfig& config) {
  const std::string message =
      fmt::format("in progress: a checkpoint at shear strain {:.4g} of {:.4g}; the summary if the run ended here",
                  checkpoint.counters.strain, ShearLength(config));
  return SummariseArchive(checkpoint, config, DeriveUnits(config), Termination::kInterrupted, message,
                          checkpoint.counters.wall_seconds, checkpoint.counters.cpu_seconds);
}

}  // namespace dst
