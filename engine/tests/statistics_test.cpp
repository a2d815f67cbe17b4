#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "measure.hpp"
#include "packing.hpp"
#include "statistics.hpp"

namespace dst {
namespace {

std::vector<double> Ar1(std::size_t n, double rho, std::uint64_t seed, double mean = 0.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(n);
  double v = 0.0;
  for (auto& e : x) {
    v = rho * v + std::sqrt(1 - rho * rho) * g(rng);
    e = mean + v;
  }
  return x;
}

TEST(BlockAverage, ErrorMatchesCorrelatedTheory) {
  // AR(1) with unit variance: var(mean) ~ (1 + rho)/(1 - rho) / n.
  const double rho = 0.9;
  const std::size_t n = 1 << 16;
  const double expected = std::sqrt((1 + rho) / (1 - rho) / n);
  int inside = 0;
  const int replicas = 40;
  for (int r = 0; r < replicas; ++r) {
    const auto x = Ar1(n, rho, 100 + r);
    const Estimate e = BlockAverage(x);
    EXPECT_GT(e.err, 0.7 * expected);
    EXPECT_LT(e.err, 1.6 * expected);
    if (std::abs(e.value) < 2 * e.err) ++inside;
  }
  EXPECT_GE(inside, replicas * 8 / 10);  // ~95 % expected
  // the naive error would be ~sqrt(19) times too small
  EXPECT_GT(BlockAverage(Ar1(n, rho, 7)).err, 3.0 / std::sqrt(double(n)));
}

// The flag that stops run.target_rel_error from trusting a short series: a series
// a few correlation times long (tau ~ 1/(1 - rho) = 1000 samples here) cannot
// reach a plateau, a series thousands of correlation times long does, almost always.
TEST(BlockAverage, ConvergedOnlyWhenTheSeriesIsLongAgainstItsCorrelationTime) {
  const double rho = 0.999;
  int short_converged = 0, long_converged = 0;
  const int replicas = 20;
  for (int r = 0; r < replicas; ++r) {
    if (BlockAverage(Ar1(4000, rho, 500 + r)).converged) ++short_converged;
    if (BlockAverage(Ar1(1 << 22, rho, 700 + r)).converged) ++long_converged;
  }
  EXPECT_LE(short_converged, 2);
  EXPECT_GE(long_converged, replicas - 2);
  // Uncorrelated samples converge at the first level.
  EXPECT_TRUE(BlockAverage(Ar1(4096, 0.0, 9)).converged);
  // A constant series (phi at constant volume) has error 0 and is converged.
  const Estimate c = BlockAverage(std::vector<double>(1000, 0.7));
  EXPECT_LT(c.err, 1e-12);
  EXPECT_TRUE(c.converged);
}

// The curve behind BlockAverage (what `dst show --blocking` prints): its levels pair
// blocks, its error and flag are BlockAverage's, and the samples it says a plateau
// needs (kMinPlateauBlocks blocks after the plateau level) are enough: a series of
// the same process twice that long converges in at least half the replicas (a
// minimum, not a promise: the curve may level off further out), where the short one
// did not.
TEST(AnalyseBlocking, LevelsErrorAndTheSamplesAPlateauNeeds) {
  const double rho = 0.99;  // correlation time ~100 samples
  int short_converged = 0, long_converged = 0;
  const int replicas = 20;
  for (int r = 0; r < replicas; ++r) {
    const std::vector<double> x = Ar1(1500, rho, 900 + r);
    const BlockingCurve c = AnalyseBlocking(x);
    const Estimate e = BlockAverage(x);
    EXPECT_EQ(c.err, e.err);
    EXPECT_EQ(c.converged, e.converged);
    ASSERT_FALSE(c.levels.empty());
    EXPECT_EQ(c.levels[0].block_size, 1u);
    EXPECT_EQ(c.levels[0].blocks, x.size());
    for (std::size_t l = 1; l < c.levels.size(); ++l) {
      EXPECT_EQ(c.levels[l].block_size, 2 * c.levels[l - 1].block_size);
      EXPECT_EQ(c.levels[l].blocks, c.levels[l - 1].blocks / 2);
    }
    EXPECT_LT(c.levels.back().blocks, 8u);  // blocked until fewer than 4 would remain
    if (c.converged) {
      ++short_converged;
      continue;
    }
    const std::size_t needed = c.samples_needed;
    EXPECT_EQ(needed, kMinPlateauBlocks << (c.plateau + 1));
    EXPECT_GT(needed, x.size());
    if (AnalyseBlocking(Ar1(2 * needed, rho, 1900 + r)).converged) ++long_converged;
  }
  EXPECT_LE(short_converged, 4);
  EXPECT_GE(long_converged, (replicas - short_converged) / 2);
}

// The split test the target stop adds to convergence: a stationary correlated
// series passes (|z| < 2 in ~95 % of replicas), the same series with a drift of a
// few of its standard errors does not, although blocking calls both converged.
TEST(HalvesDriftZ, PassesStationarySeriesAndCatchesADrift) {
  const double rho = 0.9;
  const std::size_t n = 1 << 15;
  int stationary_pass = 0, drift_caught = 0, drift_converged = 0;
  const int replicas = 40;
  for (int r = 0; r < replicas; ++r) {
    auto x = Ar1(n, rho, 900 + r);
    if (HalvesDriftZ(x) < 2.0) ++stationary_pass;
    // A linear drift of 0.5 over the series: the halves differ by 0.25, ~5 of their
    // combined standard errors (each half: sqrt((1 + rho)/(1 - rho)/(n/2)) = 0.034).
    for (std::size_t k = 0; k < n; ++k) x[k] += 0.5 * static_cast<double>(k) / n;
    if (HalvesDriftZ(x) >= 2.0) ++drift_caught;
    if (BlockAverage(x).converged) ++drift_converged;
  }
  EXPECT_GE(stationary_pass, 34);
  EXPECT_GE(drift_caught, replicas * 9 / 10);
  EXPECT_GE(drift_converged, replicas / 4);  // why convergence alone is not enough
  EXPECT_TRUE(std::isinf(HalvesDriftZ({1, 2, 3})));
  EXPECT_EQ(HalvesDriftZ(std::vector<double>(64, 0.5)), 0.0);
}

// mu's estimator: with a denominator that fluctuates strongly (sd 0.8 of its mean,
// as the band sigma_yy near jamming), the mean of per-sample ratios is biased and
// the ratio of means is not; its delta-method error covers the truth at ~95 %.
TEST(RatioOfMeans, UnbiasedWhereTheMeanOfRatiosIsNot) {
  const double r_true = 0.4;
  int inside = 0;
  const int replicas = 40;
  double mean_of_ratios = 0.0;
  for (int rep = 0; rep < replicas; ++rep) {
    const auto noise_b = Ar1(1 << 14, 0.8, 500 + rep);
    const auto noise_a = Ar1(1 << 14, 0.8, 900 + rep);
    std::vector<double> a(noise_b.size()), b(noise_b.size());
    double sum_ratio = 0.0;
    for (std::size_t t = 0; t < b.size(); ++t) {
      // sigma_yy > 0 with a heavy relative spread: log-normal, mean exactly 1, sd 0.94.
      b[t] = std::exp(0.8 * noise_b[t] - 0.32);
      // sigma_xy follows sigma_yy only halfway, so <a>/<b> = r_true exactly while
      // <a/b> = r_true (1 + <1/b>)/2 = 1.45 r_true.
      a[t] = r_true * (0.5 * b[t] + 0.5) + 0.05 * noise_a[t];
      sum_ratio += a[t] / b[t];
    }
    mean_of_ratios += sum_ratio / static_cast<double>(b.size()) / replicas;
    const Estimate e = RatioOfMeans(a, b);
    EXPECT_TRUE(std::isfinite(e.err));
    EXPECT_GT(e.err, 0.0);
    if (std::abs(e.value - r_true) < 2 * e.err) ++inside;
  }
  EXPECT_GE(inside, replicas * 8 / 10);
  // The bias the estimator exists to avoid.
  EXPECT_GT(mean_of_ratios, 1.3 * r_true);
}

TEST(RatioOfMeans, DegenerateInputsGiveNaN) {
  EXPECT_TRUE(std::isnan(RatioOfMeans({}, {}).value));
  EXPECT_TRUE(std::isnan(RatioOfMeans({1.0, 2.0}, {0.0, 0.0}).value));
  EXPECT_TRUE(std::isnan(RatioOfMeans({1.0, 2.0}, {1.0}).value));
  EXPECT_TRUE(std::isinf(RatioOfMeans({1.0, 2.0}, {1.0}).err));
}

TEST(BlockAverage, TooFewSamplesHaveInfiniteError) {
  EXPECT_FALSE(BlockAverage({1.0, 2.0, 3.0}).converged);
  EXPECT_TRUE(std::isinf(BlockAverage({1.0, 2.0}).err));
}

TEST(Mser, FindsTheEndOfATransient) {
  auto x = Ar1(2000, 0.5, 3, 1.0);
  for (std::size_t k = 0; k < 400; ++k) x[k] += 5.0 * std::exp(-double(k) / 80.0);
  const std::size_t cut = DetectTransientMser(x);
  EXPECT_GT(cut, 150u);
  EXPECT_LT(cut, 800u);
  EXPECT_LT(DetectTransientMser(Ar1(2000, 0.5, 4)), 400u);  // stationary: little or nothing cut
}

TEST(Band, DiskAreaBelowMatchesNumericalIntegration) {
  for (double h : {-0.6, -0.3, 0.0, 0.2, 0.49, 0.7}) {
    const double r = 0.5;
    double area = 0.0;
    const int m = 200000;
    for (int k = 0; k < m; ++k) {
      const double y = -r + (k + 0.5) * 2 * r / m;
      if (y < h) area += 2 * std::sqrt(r * r - y * y) * 2 * r / m;
    }
    EXPECT_NEAR(DiskAreaBelow(r, h), area, 1e-6) << h;
  }
}

TEST(Band, SegmentFraction) {
  const Band b{1.0, 3.0};
  EXPECT_DOUBLE_EQ(SegmentFractionInside(0.0, 2.0, b), 0.5);
  EXPECT_DOUBLE_EQ(SegmentFractionInside(2.0, -0.5, b), 1.0);
  EXPECT_DOUBLE_EQ(SegmentFractionInside(3.5, 1.0, b), 0.0);
  EXPECT_DOUBLE_EQ(SegmentFractionInside(2.0, 0.0, b), 1.0);
}

}  // namespace
}  // namespace dst
