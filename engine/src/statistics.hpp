// Steady-state statistics of a time series: transient detection and the
// standard error of a correlated mean.
#pragma once

#include <cstddef>
#include <vector>

#include "dst/engine/blocking.hpp"
#include "dst/engine/summary.hpp"

namespace dst {

// Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989): the standard error of the
// mean of correlated samples from repeated pairwise blocking. The error estimate
// grows with block size until blocks are uncorrelated; we take the first level
// whose successor does not rise by more than its own uncertainty, and never less
// than the largest estimate among levels with at least 16 blocks (conservative,
// since a short series underestimates the error). Fewer than 4 samples: err = inf.
// converged: that plateau exists and the level after it still has >= 16 blocks;
// otherwise the series is too short for its correlation time and err is a lower
// bound (the rise of the blocking curve is not over).
// The curve itself: AnalyseBlocking (dst/engine/blocking.hpp).
Estimate BlockAverage(const std::vector<double>& x);

// Stationarity of a steady-state series (a Geweke-style split test): the means of
// its first and second halves, each with its BlockAverage error, differ by
// |m1 - m2| / sqrt(e1^2 + e2^2) standard errors. A drift (a transient MSER did not
// remove, a slow compaction) shows as a large value while blocking can still report
// a converged error. Fewer than 8 samples: infinity.
double HalvesDriftZ(const std::vector<double>& x);

// The ratio of means r = <a>/<b> of two series sampled together (mu =
// <sigma_xy>/<sigma_yy>), with the delta-method error: the BlockAverage error of
// the linearised series (a_t - r b_t)/<b>, so the correlation of both series is
// blocked together. Not the mean of the per-sample ratios, which is biased when b
// fluctuates strongly. Empty, mismatched or <b> = 0: value NaN, err inf.
Estimate RatioOfMeans(const std::vector<double>& a, const std::vector<double>& b);

// RatioOfMeans's linearised series (a_t - r b_t)/<b>, with r in *ratio; empty (r
// NaN) where RatioOfMeans has no estimate.
std::vector<double> LinearisedRatio(const std::vector<double>& a, const std::vector<double>& b, double* ratio);

// MSER-5 (White, Simulation 69, 323 (1997)): batch the series in means of 5 and
// choose the truncation d (at most half the batches) minimising
// var(tail) / (n - d)^2; returns the number of samples to discard.
std::size_t DetectTransientMser(const std::vector<double>& x);

}  // namespace dst
