#include "sampler.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "statistics.hpp"

namespace dst {

void RecordSample(RunArchive* a, const NeighborList& list, const RunConfig& config, const Units& units) {
  const BandSample b = MeasureBand(a->state, list, units.kn, config.system.excluded_layers);
  Series& se = a->series;
  se.step.push_back(a->counters.step);
  se.time.push_back(a->counters.time);
  se.strain.push_back(a->counters.strain);
  const double gd = units.gammadot;
  const double values[] = {b.phi,          b.sigma_xy / gd, b.sigma_yy > 0 ? b.sigma_xy / b.sigma_yy : 0.0,
                           b.sigma_xy,     b.sigma_yy,      b.sigma_xx,
                           b.chi_f,        b.z,             b.sliding,
                           b.mean_overlap, b.max_overlap,   b.velocity_slope / gd,
                           b.wall_shear,   b.wall_normal,   b.gap,
                           b.chi_f_force};
  static_assert(std::size(values) == std::size(kObservables));
  for (std::size_t k = 0; k < std::size(kObservables); ++k) se.values[kObservables[k]].push_back(values[k]);
  if (a->velocity_profile_sum.empty()) {
    a->velocity_profile_sum.assign(config.output.velocity_bins, 0.0);
    a->velocity_profile_count.assign(config.output.velocity_bins, 0.0);
  }
  AccumulateVelocityProfile(a->state, a->velocity_profile_sum, a->velocity_profile_count);
  // The same sample once more into its block (a second pass, so the all-sample sums
  // keep the order of additions they always had).
  const std::size_t bins = a->velocity_profile_sum.size();
  VelocityProfileBlocks& blocks = a->velocity_profile_blocks;
  const long long sample = static_cast<long long>(se.size()) - 1;
  if (blocks.first_sample.empty() || sample % static_cast<long long>(kSamplesPerProfileBlock) == 0) {
    blocks.first_sample.push_back(sample);
    blocks.sum.resize(blocks.sum.size() + bins, 0.0);
    blocks.count.resize(blocks.count.size() + bins, 0.0);
  }
  std::vector<double> sum(bins, 0.0), count(bins, 0.0);
  AccumulateVelocityProfile(a->state, sum, count);
  const std::size_t at = blocks.sum.size() - bins;
  for (std::size_t b = 0; b < bins; ++b) {
    blocks.sum[at + b] += sum[b];
    blocks.count[at + b] += count[b];
  }
}


std::size_t TransientSamples(const Series& se, double transient) {
  if (transient >= 0) {
    return static_cast<std::size_t>(std::lower_bound(se.strain.begin(), se.strain.end(), transient) -
                                    se.strain.begin());
  }
  // Detect it on the slowest observables, keeping the latest: eta, phi, chi_f and
  // the band pressure, which is where a gap not yet relaxed (a state left by the
  // drained settle, a wall still moving) shows first.
  std::size_t cut = 0;
  for (const char* name : {"eta", "phi", "chi_f", "pressure"})
    cut = std::max(cut, DetectTransientMser(se.values.at(name)));
  return cut;
}

namespace {
std::vector<double> From(const std::vector<double>& v, std::size_t first) {
  return std::vector<double>(v.begin() + std::min(first, v.size()), v.end());
}
}  // namespace

double SteadyDriftZ(const Series& se, const std::string& name, std::size_t first) {
  return HalvesDriftZ(From(se.values.at(name), first));
}

Estimate SteadyRatio(const Series& se, const std::string& numerator, const std::string& denominator,
                     std::size_t first) {
  return RatioOfMeans(From(se.values.at(numerator), first), From(se.values.at(denominator), first));
}

Estimate SteadyEstimate(const Series& se, const std::string& name, std::size_t first) {
  return BlockAverage(From(se.values.at(name), first));
}

BlockingCurve MeasuredBlocking(const RunArchive& run, const std::string& name) {
  if (!run.has_summary) throw std::runtime_error("the run file has no summary (the run has not finished)");
  const Series& se = run.series;
  // The summary's first averaged sample: transient_strain is that sample's strain,
  // so the run.transient form of TransientSamples finds it again.
  const std::size_t first = TransientSamples(se, run.summary.transient_strain);
  auto series = [&](const std::string& observable) -> const std::vector<double>& {
    const auto it = se.values.find(observable);
    if (it == se.values.end()) throw std::runtime_error("the run file has no /observables/" + observable);
    return it->second;
  };
  if (name == "mu") {
    // The summary's mu = <sigma_xy>/<pressure>: its error blocks the linearised series.
    double ratio = 0.0;
    return AnalyseBlocking(
        LinearisedRatio(From(series("sigma_xy"), first), From(series("pressure"), first), &ratio));
  }
  return AnalyseBlocking(From(series(name), first));
}

double ShearStrainCap(const RunSettings& run, double gammadot) {
  return run.max_time > 0 ? std::min(run.strain, run.max_time * gammadot) : run.strain;
}

std::optional<std::string> TargetErrorReached(const RunSettings& run, const Series& se, double strain,
                                              double gammadot) {
  const std::size_t first = TransientSamples(se, run.transient);
  const Estimate eta = SteadyEstimate(se, "eta", first), phi = SteadyEstimate(se, "phi", first);
  const double first_strain = first < se.size() ? se.strain[first] : strain;
  const double measured_time = (strain - first_strain) / gammadot;
  // An error estimate that has not converged is a lower bound: stopping on it
  // is how short runs came to claim phi errors 20x too small (results/error_bars/).
  // A converged error still says nothing of a drift, so the halves must agree too
  // (kMaxDriftZ standard errors): at J = 0.03 runs stopped while phi still fell by
  // 0.006 and re-ran 3-4 errors away.
  if (measured_time >= run.min_measure_time && eta.converged && phi.converged &&
      SteadyDriftZ(se, "eta", first) < kMaxDriftZ && SteadyDriftZ(se, "phi", first) < kMaxDriftZ &&
      eta.err < run.target_rel_error * std::abs(eta.value) && phi.err < run.target_phi_error) {
    return fmt::format("eta error below {} of eta and phi error below {} (both converged, "
                       "halves agree), after {:.0f} of averaging",
                       run.target_rel_error, run.target_phi_error, measured_time);
  }
  return std::nullopt;
}

}  // namespace dst
