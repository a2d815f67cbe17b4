// The 95 % profile-likelihood interval of a combination law's exponent b
// (CombinationFit::b_profile_low/high), the interval compared with the paper.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "dst/fitter/combination.hpp"

using namespace dst::fitter;

namespace {
std::vector<CombinationPoint> NoisyLaw(const CombinationLaw& law, int groups, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<CombinationPoint> points;
  for (int i = 0; i < groups; ++i) {
    const double chi = i / (groups - 1.0);
    points.push_back({chi, law(chi) + sigma * unit(rng), sigma});
  }
  return points;
}
}  // namespace

// The interval's ends are where the profile chi^2 has risen by 3.84 times the
// covariance scale: checked against the profile itself, not against the code's walk.
TEST(ProfileInterval, EndsSitWhereTheProfileRisesBy384) {
  std::mt19937_64 rng(11);
  const auto points = NoisyLaw({0.78, 0.84, 2.0}, 10, 0.002, rng);
  const auto fit = FitCombination("phic", points, Loss::kNone, 1.0);
  ASSERT_TRUE(fit.determined) << fit.reason;
  ASSERT_TRUE(fit.b_profile_computed);
  ASSERT_TRUE(std::isfinite(fit.b_profile_low) && std::isfinite(fit.b_profile_high));
  EXPECT_LT(fit.b_profile_low, fit.b.value);
  EXPECT_GT(fit.b_profile_high, fit.b.value);
  std::vector<double> w(points.size(), 1.0 / (0.002 * 0.002));
  const double scale = fit.solver.error_scale * fit.solver.error_scale;
  const double min = CombinationProfileChi2(points, w, fit.b.value);
  for (double end : {fit.b_profile_low, fit.b_profile_high})
    EXPECT_NEAR(CombinationProfileChi2(points, w, end) - min, 3.841459 * scale, 1e-6 * (1 + min)) << end;
  // Well determined, the profile interval is close to b +- 1.96 err.
  EXPECT_NEAR(fit.b_profile_high - fit.b_profile_low, 2 * 1.959964 * fit.b.err, 0.25 * 2 * 1.959964 * fit.b.err);
}

// Over replicas of a well-posed law the 95 % interval holds the true b about
// 95 % of the time: 200 draws, at least 180 (90 %; Binomial(200, 0.95) falls
// below 180 with probability < 1e-3), and not all of them (an interval too wide
// to fail would cover always: at most 199 with probability 1 - 0.95^200).
TEST(ProfileInterval, CoversTheTrueExponent) {
  std::mt19937_64 rng(2026);
  const CombinationLaw law{0.78, 0.84, 2.0};
  int covered = 0, computed = 0;
  for (int r = 0; r < 200; ++r) {
    const auto fit = FitCombination("phic", NoisyLaw(law, 10, 0.003, rng), Loss::kNone, 1.0);
    if (!fit.determined || !fit.b_profile_computed) continue;
    ++computed;
    const double low = std::isfinite(fit.b_profile_low) ? fit.b_profile_low : 0.0;
    const double high = std::isfinite(fit.b_profile_high) ? fit.b_profile_high : INFINITY;
    covered += low <= law.b && law.b <= high;
  }
  ASSERT_GE(computed, 190);
  EXPECT_GE(covered, 0.9 * computed);
  EXPECT_LT(covered, computed);
}

// A law whose two ends barely differ locates b poorly, and then its likelihood is
// far from Gaussian in b: the profile interval is lopsided about the fitted b
// (here [0.20, 8.7] about ~1.6), which b +- 1.96 err cannot be. Where the profile
// never rises by the threshold within [1e-3, 1e3] the side is NaN (unbounded).
TEST(ProfileInterval, WeaklyDeterminedExponentGetsALopsidedInterval) {
  std::mt19937_64 rng(5);
  const auto points = NoisyLaw({1.70, 1.78, 2.2}, 8, 0.03, rng);
  const auto fit = FitCombination("m", points, Loss::kNone, 1.0);
  ASSERT_TRUE(fit.determined) << fit.reason;
  ASSERT_TRUE(fit.b_profile_computed);
  const double b = fit.b.value;
  const double up = std::isfinite(fit.b_profile_high) ? fit.b_profile_high - b : INFINITY;
  const double down = std::isfinite(fit.b_profile_low) ? b - fit.b_profile_low : b;
  EXPECT_GT(up, 1.5 * down) << fit.b_profile_low << " " << b << " " << fit.b_profile_high;
  EXPECT_TRUE(fit.b_profile_low < 2.2 && 2.2 < fit.b_profile_high);
}

// A robust loss changes the likelihood: no profile interval is claimed.
TEST(ProfileInterval, NotComputedUnderARobustLoss) {
  std::mt19937_64 rng(3);
  const auto fit = FitCombination("phic", NoisyLaw({0.78, 0.84, 2.0}, 10, 0.002, rng), Loss::kHuber, 2.0);
  ASSERT_TRUE(fit.determined) << fit.reason;
  EXPECT_FALSE(fit.b_profile_computed);
  EXPECT_TRUE(std::isnan(fit.b_profile_low) && std::isnan(fit.b_profile_high));
}

// The systematic spread of b (FitCombinationWithSystematics): one leave-one-out
// fit per group and the unweighted fit; the systematic error is the largest shift.
// One group pushed off the law by 10 errors: the fit leaving it out recovers the
// clean b, so the spread covers the shift that group caused.
TEST(Systematics, LeaveOneOutRecoversTheCleanExponent) {
  std::mt19937_64 rng(8);
  auto points = NoisyLaw({0.78, 0.84, 2.0}, 10, 0.001, rng);
  const auto clean = FitCombinationWithSystematics("phic", points);
  ASSERT_TRUE(clean.determined) << clean.reason;
  ASSERT_EQ(clean.b_leave_one_out.size(), points.size());
  double largest = std::abs(clean.b_unweighted - clean.b.value);
  for (double b : clean.b_leave_one_out) largest = std::max(largest, std::abs(b - clean.b.value));
  EXPECT_DOUBLE_EQ(clean.b_systematic, largest);

  points[7].y += 10 * points[7].err;
  const auto pulled = FitCombinationWithSystematics("phic", points);
  ASSERT_TRUE(pulled.determined) << pulled.reason;
  const double shift = std::abs(pulled.b.value - clean.b.value);
  ASSERT_GT(shift, clean.b.err) << "the pulled group must move b for this test to mean anything";
  EXPECT_LT(std::abs(pulled.b_leave_one_out[7] - clean.b.value), clean.b.err);
  EXPECT_GE(pulled.b_systematic, 0.8 * shift);
}
