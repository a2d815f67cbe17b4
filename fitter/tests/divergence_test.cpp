// Per-group divergence fits (paper Eq. eta-phi): recovery and failure modes.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dst/fitter/divergence_fit.hpp"
#include "dst/fitter/synthetic.hpp"

using namespace dst::fitter;

namespace {
std::vector<DivergencePoint> OneGroup(double phic, double k, double m, double noise, std::uint64_t seed,
                                       bool with_errors = true, int n = 20, double phi_min = 0.6,
                                       double closest = 0.005) {
  BinaryTruth truth{{phic, phic, 1.0}, {k, k, 1.0}, {m, m, 1.0}};
  SyntheticBinaryOptions o;
  o.chi = {0.5};
  o.noise = noise;
  o.points_per_group = n;
  o.phi_min = phi_min;
  o.closest_gap = closest;
  o.with_errors = with_errors;
  std::mt19937_64 rng(seed);
  return SynthesizeBinary(truth, o, rng).front().points;
}
}  // namespace

struct TruthCase {
  double phic, k, m;
};

class DivergenceRecovery : public ::testing::TestWithParam<TruthCase> {};

TEST_P(DivergenceRecovery, WithinThreeSigma) {
  const auto truth = GetParam();
  for (bool with_errors : {true, false}) {
    const auto fit = FitDivergence("g", 0.5, 0.0, OneGroup(truth.phic, truth.k, truth.m, 0.03, 7, with_errors), {});
    ASSERT_TRUE(fit.determined) << fit.reason;
    EXPECT_EQ(fit.solver.termination, "CONVERGENCE");
    EXPECT_LT(std::abs(fit.phic.value - truth.phic), 3 * fit.phic.err);
    EXPECT_LT(std::abs(fit.m.value - truth.m), 3 * fit.m.err);
    EXPECT_LT(std::abs(fit.log_k.value - std::log(truth.k)), 3 * fit.log_k.err);
    EXPECT_GT(fit.phic.err, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(ParameterSets, DivergenceRecovery,
                         ::testing::Values(TruthCase{0.78, 1.0, 2.0}, TruthCase{0.84, 0.5, 1.5},
                                           TruthCase{0.81, 3.0, 2.6}, TruthCase{0.70, 0.2, 1.2}));

TEST(DivergenceFit, TooFewPointsNotDetermined) {
  auto pts = OneGroup(0.8, 1, 2, 0.03, 1);
  pts.resize(3);
  const auto fit = FitDivergence("g", 0.5, 0, pts, {});
  EXPECT_FALSE(fit.determined);
  EXPECT_NE(fit.reason.find("fewer than parameters+1"), std::string::npos) << fit.reason;
}

TEST(DivergenceFit, FarFromDivergenceNotDetermined) {
  // phi in 0.5 .. 0.6 while phic = 0.84: a gap of 0.24 or more. Over many
  // replicas none may come out "determined" (a number would be wrong there).
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const auto pts = OneGroup(0.84, 0.5, 1.5, 0.03, seed, true, 20, 0.5, 0.24);
    const auto fit = FitDivergence("g", 0.5, 0, pts, {});
    EXPECT_FALSE(fit.determined) << "seed " << seed << ": phic " << fit.phic.value << " +- " << fit.phic.err;
    EXPECT_FALSE(fit.reason.empty());
  }
}

TEST(DivergenceFit, PhicOnItsBoundNotDetermined) {
  // Noiseless data diverging 1e-9 above the last point: the fit cannot place
  // phic anywhere but on the bound max(phi).
  std::vector<DivergencePoint> pts;
  for (int i = 0; i < 10; ++i) {
    const double phi = 0.70 + 0.01 * i;
    pts.push_back({phi, std::pow(0.79 + 1e-9 - phi, -2.0), kNaN, kNaN, ""});
  }
  const auto fit = FitDivergence("g", 0.5, 0, pts, {});
  EXPECT_FALSE(fit.determined);
  EXPECT_NE(fit.reason.find("bound"), std::string::npos) << fit.reason;
}

TEST(DivergenceFit, RobustLossResistsOutlier) {
  auto pts = OneGroup(0.80, 1.0, 2.0, 0.02, 11);
  pts[10].eta *= 5;  // one wild point
  DivergenceOptions plain, cauchy;
  cauchy.loss = Loss::kCauchy;
  const auto a = FitDivergence("g", 0.5, 0, pts, plain);
  const auto b = FitDivergence("g", 0.5, 0, pts, cauchy);
  ASSERT_TRUE(b.determined) << b.reason;
  EXPECT_LT(std::abs(b.m.value - 2.0), std::abs(a.m.value - 2.0));
  EXPECT_LT(std::abs(b.m.value - 2.0), 3 * b.m.err);
}

// One draw inside 3 sigma proves little: a fit whose errors are ten times too large
// passes it, and one that is right passes it by luck. Over many noise draws the pulls
// (estimate - truth)/err of honest errors fall inside 1 sigma 68.3 % of the time and
// inside 2 sigma 95.4 %; the bounds below are the binomial 0.1 % quantiles of those
// counts for the number of draws, so a correct fitter fails one of these checks about
// once in a thousand runs of the suite (fixed seeds: never flaky), and errors off by
// a factor 1.5 either way fail it.
TEST_P(DivergenceRecovery, ErrorsCoverTheTruthOverManyDraws) {
  const auto truth = GetParam();
  constexpr int kDraws = 200;
  struct Coverage {
    const char* name;
    int within1 = 0, within2 = 0;
  };
  Coverage phic{"phic"}, m{"m"}, log_k{"log_k"};
  for (std::uint64_t seed = 1; seed <= kDraws; ++seed) {
    const auto fit = FitDivergence("g", 0.5, 0.0, OneGroup(truth.phic, truth.k, truth.m, 0.03, 1000 + seed), {});
    ASSERT_TRUE(fit.determined) << "seed " << seed << ": " << fit.reason;
    const auto count = [](Coverage& c, double value, double exact, double err) {
      const double pull = std::abs(value - exact) / err;
      c.within1 += pull < 1;
      c.within2 += pull < 2;
    };
    count(phic, fit.phic.value, truth.phic, fit.phic.err);
    count(m, fit.m.value, truth.m, fit.m.err);
    count(log_k, fit.log_k.value, std::log(truth.k), fit.log_k.err);
  }
  // Binomial(200, 0.683): 0.1 % and 99.9 % quantiles 116 and 156; Binomial(200, 0.954): 0.1 % quantile 181.
  for (const Coverage* c : {&phic, &m, &log_k}) {
    EXPECT_GE(c->within1, 116) << c->name << ": " << c->within1 << "/" << kDraws << " pulls inside 1 sigma (errors too small)";
    EXPECT_LE(c->within1, 156) << c->name << ": " << c->within1 << "/" << kDraws << " pulls inside 1 sigma (errors too large)";
    EXPECT_GE(c->within2, 181) << c->name << ": " << c->within2 << "/" << kDraws << " pulls inside 2 sigma";
  }
}

// The phi-error weights must be those of the reported solution. A refit with each
// point's eta_err replaced by its effective sigma at the reported (m, phic), and
// phi taken as exact, is then the same fit. The rows are the committed binary
// table's N_f = 0 group (two seeds per row) after its J = 1e-5 row went to 6
// strain: there the plain iteration oscillates (each step undoes 93 % of the last)
// and its 8th solve gave m = 1.913 where the fixed point is 1.872.
TEST(DivergenceFit, PhiErrorWeightsAreThoseOfTheReportedSolution) {
  const std::vector<DivergencePoint> pts = {
      {0.70403494621206297, 4.8210985076659219, 0.038242992241487583, 0.00070239249949621829, ""},
      {0.75969183929167872, 13.450579048907262, 0.07974148314046843, 0.00017615126170233679, ""},
      {0.79633151858796847, 34.963949345009169, 0.29825041674228142, 0.00052386507743529265, ""},
      {0.8183231108111555, 86.88404568468934, 0.83490854942975767, 0.00035533235705503818, ""},
      {0.83062306694392896, 212.1390609683562, 1.997162609988224, 0.00021854360273954043, ""},
      {0.83738661347154508, 540.00516531512358, 4.9996632759649122, 0.00026071806922516874, ""},
      {0.84234367962119205, 1394.4346993950369, 38.105473936681165, 0.00065614326886492824, ""},
      {0.84423128545808024, 3756.3685516258138, 48.031042395811482, 0.00055247683903242306, ""},
      {0.84572772268140728, 10796.505043271034, 214.118918101085, 0.00045528697315700832, ""},
  };
  const GroupFit fit = FitDivergence("0", 0.0, 0.0, pts, {});
  ASSERT_TRUE(fit.determined) << fit.reason;
  EXPECT_TRUE(fit.effective_variance_settled);
  EXPECT_LE(fit.solves, DivergenceOptions{}.max_weight_solves);
  std::vector<DivergencePoint> reweighted = pts;
  for (DivergencePoint& p : reweighted) {
    p.eta_err = p.eta * EffectiveSigmaLogEta(p.eta_err / p.eta, p.phi_err, fit.m.value, fit.phic.value - p.phi);
    p.phi_err = kNaN;
  }
  const GroupFit refit = FitDivergence("0", 0.0, 0.0, reweighted, {});
  ASSERT_TRUE(refit.determined) << refit.reason;
  EXPECT_NEAR(refit.m.value, fit.m.value, 1e-5);
  EXPECT_NEAR(refit.phic.value, fit.phic.value, 1e-6);
  // And the errors are the refit's: the covariance belongs to the same weights.
  EXPECT_NEAR(refit.m.err / fit.m.err, 1.0, 1e-3);
}

// A group whose weights have not settled within the allowed solves is not
// determined, and says why (the same group settles with the default allowance).
TEST(DivergenceFit, WeightsThatDoNotSettleLeaveTheGroupUndetermined) {
  auto pts = OneGroup(0.8, 1, 2, 0.03, 3);
  for (DivergencePoint& p : pts) p.phi_err = 0.002;
  DivergenceOptions o;
  const GroupFit settled = FitDivergence("g", 0.5, 0, pts, o);
  ASSERT_TRUE(settled.determined) << settled.reason;
  ASSERT_GT(settled.solves, 2);
  o.max_weight_solves = 2;
  const GroupFit fit = FitDivergence("g", 0.5, 0, pts, o);
  EXPECT_FALSE(fit.effective_variance_settled);
  EXPECT_FALSE(fit.determined);
  EXPECT_NE(fit.reason.find("did not settle in 2 solves"), std::string::npos) << fit.reason;
}
