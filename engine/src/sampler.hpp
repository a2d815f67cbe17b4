// The sampler of the measured shear and its stop rule: what a sample records,
// where the transient ends (run.transient, or detected), the steady estimates,
// and when a run may stop early (run.target_rel_error) or must (run.max_time).
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "dst/engine/config.hpp"
#include "measure.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/engine/simulation.hpp"
#include "dst/engine/summary.hpp"

namespace dst {

// Observable names in /observables, in the order they are sampled. Append at the
// end: a checkpoint of an older build lacks the newest (NaN before the resume).
inline constexpr const char* kObservables[] = {
    "phi", "eta", "mu", "sigma_xy", "pressure", "sigma_xx", "chi_f", "z", "sliding_fraction",
    "mean_overlap", "max_overlap", "velocity_slope", "wall_shear_stress", "wall_normal_stress",
    "gap", "chi_f_force"};

// One sample of the band (list.forces must hold every pair's force): appends
// every kObservables entry at the current counters, and the velocity profile.
void RecordSample(RunArchive* a, const NeighborList& list, const RunConfig& config, const Units& units);

// The first sample of the steady state: at run.transient (>= 0), else the latest
// MSER cut of eta, phi, chi_f and the band pressure.
std::size_t TransientSamples(const Series& series, double transient);

// Estimates over the samples from first on.
Estimate SteadyEstimate(const Series& series, const std::string& name, std::size_t first);
Estimate SteadyRatio(const Series& series, const std::string& numerator, const std::string& denominator,
                     std::size_t first);
double SteadyDriftZ(const Series& series, const std::string& name, std::size_t first);

// run.strain, or the strain of run.max_time sheared if that comes first.
double ShearStrainCap(const RunSettings& run, double gammadot);

// The target-error stop test at the current strain: the reason to stop, or none.
// Stops only after run.min_measure_time of averaging, on converged errors of eta
// and phi below their targets whose halves agree (HalvesDriftZ < kMaxDriftZ).
inline constexpr double kMaxDriftZ = 2.0;
std::optional<std::string> TargetErrorReached(const RunSettings& run, const Series& series, double strain,
                                              double gammadot);

}  // namespace dst
