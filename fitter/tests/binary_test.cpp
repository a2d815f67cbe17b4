// Binary fits: combination laws (paper Eq. phic, eta-chi), two-stage and joint.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dst/fitter/binary_fit.hpp"
#include "dst/fitter/synthetic.hpp"

using namespace dst::fitter;

namespace {
void ExpectLawWithin(const CombinationFit& fit, const CombinationLaw& truth, double sigmas) {
  ASSERT_TRUE(fit.determined) << fit.quantity << ": " << fit.reason;
  EXPECT_LT(std::abs(fit.frictional.value - truth.frictional), sigmas * fit.frictional.err) << fit.quantity << "_f";
  EXPECT_LT(std::abs(fit.frictionless.value - truth.frictionless), sigmas * fit.frictionless.err) << fit.quantity << "_nf";
  EXPECT_LT(std::abs(fit.b.value - truth.b), sigmas * fit.b.err) << "b_" << fit.quantity;
}
}  // namespace

class BinaryRecovery : public ::testing::TestWithParam<BinaryTruth> {};

TEST_P(BinaryRecovery, JointAndTwoStageWithinThreeSigma) {
  std::mt19937_64 rng(2024);
  const auto truth = GetParam();
  const auto groups = SynthesizeBinary(truth, {}, rng);
  const auto fit = FitBinary(groups, {});
  ASSERT_EQ(fit.method, "joint") << fit.joint.reason;
  for (const auto* set : {&fit.joint.laws, &fit.two_stage}) {
    ExpectLawWithin(set->phic, truth.phic, 3);
    ExpectLawWithin(set->k, truth.k, 3);
    ExpectLawWithin(set->m, truth.m, 3);
  }
}

INSTANTIATE_TEST_SUITE_P(
    ParameterSets, BinaryRecovery,
    ::testing::Values(BinaryTruth{},  // phic 0.78/0.84 b=2, k 1/0.5 b=0.4, m 2/1.5 b=2.2
                      BinaryTruth{{0.76, 0.83, 1.2}, {2.0, 0.8, 1.0}, {2.4, 1.3, 0.7}},
                      BinaryTruth{{0.80, 0.845, 3.0}, {0.6, 1.5, 0.6}, {1.8, 2.2, 1.5}}));

TEST(BinaryFit, OneGroupCombinationNotDetermined) {
  std::mt19937_64 rng(5);
  SyntheticBinaryOptions o;
  o.chi = {0.5};
  const auto fit = FitBinary(SynthesizeBinary({}, o, rng), {});
  ASSERT_EQ(fit.groups.size(), 1u);
  EXPECT_TRUE(fit.groups[0].determined);
  EXPECT_EQ(fit.method, "none");
  EXPECT_EQ(fit.Chosen(), nullptr);
  const auto j = ToJson(fit);
  EXPECT_TRUE(j["phic_f"]["value"].is_null());
  EXPECT_FALSE(j["phic_f"]["determined"].get<bool>());
  EXPECT_FALSE(j["two_stage"]["determined"].get<bool>());
}

TEST(BinaryFit, ThreeGroupsTwoStageNotDetermined) {
  std::mt19937_64 rng(5);
  SyntheticBinaryOptions o;
  o.chi = {0.0, 0.5, 1.0};
  const auto fit = FitBinary(SynthesizeBinary({}, o, rng), {});
  EXPECT_FALSE(fit.two_stage.phic.determined);
  EXPECT_NE(fit.two_stage.phic.reason.find("fewer than parameters+1"), std::string::npos);
}

TEST(BinaryFit, UndeterminedGroupIsSkippedNotUsed) {
  std::mt19937_64 rng(9);
  auto groups = SynthesizeBinary({}, {}, rng);
  groups[2].points.resize(3);  // too few points
  groups[2].chi_f.resize(3);
  const auto fit = FitBinary(groups, {});
  EXPECT_FALSE(fit.groups[2].determined);
  EXPECT_EQ(fit.two_stage.phic.solver.points, 5);
  const auto j = ToJson(fit);
  EXPECT_FALSE(j["groups"][2].contains("phic"));
  EXPECT_TRUE(j["groups"][2].contains("reason"));
}

TEST(BinaryFit, JsonHasTopLevelKeys) {
  std::mt19937_64 rng(1);
  const auto j = ToJson(FitBinary(SynthesizeBinary({}, {}, rng), {}));
  for (const char* key : {"phic_f", "phic_nf", "b_phic", "k_f", "k_nf", "b_k", "m_f", "m_nf", "b_m"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_TRUE(j[key]["value"].is_number()) << key;
    EXPECT_TRUE(j[key]["err"].is_number()) << key;
  }
  for (const char* key : {"method", "two_stage", "joint", "groups", "solver", "reduced_chi2"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["solver"]["termination"], "CONVERGENCE");
}

TEST(BinaryFit, PredictionLawsFallBackPerQuantity) {
  std::mt19937_64 rng(1);
  auto fit = FitBinary(SynthesizeBinary({}, {}, rng), {});
  ASSERT_EQ(fit.method, "joint");
  {
    const auto laws = PredictionLawsOf(fit);
    ASSERT_TRUE(laws.complete());
    for (const auto* law : {&laws.phic, &laws.k, &laws.m}) {
      EXPECT_EQ((*law)->form, ChiLawForm::kCombination);
      EXPECT_EQ((*law)->source, "joint");
    }
    EXPECT_EQ(laws.m->combination.b, fit.joint.laws.m.b.value);
  }
  // As with our binary series: the m law rank-deficient, so no method is chosen.
  fit.two_stage.m.determined = false;
  fit.two_stage.m.reason = "covariance rank-deficient";
  fit.joint.determined = false;
  fit.method = "none";
  const auto laws = PredictionLawsOf(fit);
  ASSERT_TRUE(laws.complete());
  EXPECT_EQ(laws.phic->source, "two_stage");
  EXPECT_EQ(laws.phic->combination.b, fit.two_stage.phic.b.value);
  EXPECT_EQ(laws.k->source, "two_stage");
  ASSERT_EQ(laws.m->form, ChiLawForm::kInterpolated);
  EXPECT_NE(laws.m->reason.find("rank-deficient"), std::string::npos);
  ASSERT_EQ(laws.m->knots.size(), fit.groups.size());
  for (const auto& g : fit.groups) EXPECT_DOUBLE_EQ((*laws.m)(g.chi), g.m.value);
  const auto j = ToJson(fit)["laws"];
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(j["m"]["form"], "interpolated");
  EXPECT_EQ(j["phic"]["form"], "combination");
  // Fewer than two determined groups: no law to interpolate.
  for (std::size_t i = 1; i < fit.groups.size(); ++i) fit.groups[i].determined = false;
  const auto sparse = PredictionLawsOf(fit);
  EXPECT_FALSE(sparse.complete());
  EXPECT_NE(sparse.reason.find("m:"), std::string::npos);
}

// laws.covariance (all three laws together) must hold each law's own
// covariance as its diagonal block, for the joint fit (one 9 x 9 matrix) and
// for the two-stage one (propagated through the combination fits'
// sensitivities); and it must carry the groups' phic-m correlation between
// the laws, which is why it exists.
TEST(BinaryFit, LawCovarianceBlocksAreTheLawsOwnAndCorrelateThem) {
  for (bool joint : {true, false}) {
    SCOPED_TRACE(joint ? "joint" : "two_stage");
    std::mt19937_64 rng(99);
    BinaryFitOptions options;
    options.joint = joint;
    const auto fit = FitBinary(SynthesizeBinary(BinaryTruth{}, {}, rng), options);
    ASSERT_EQ(fit.method, joint ? "joint" : "two_stage");
    const auto laws = PredictionLawsOf(fit);
    ASSERT_EQ(laws.covariance.size(), 81u);
    const ChiLaw* own[3] = {&*laws.phic, &*laws.k, &*laws.m};
    for (int q = 0; q < 3; ++q)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          const double expected = own[q]->covariance[a * 3 + b];
          EXPECT_NEAR(laws.covariance[(3 * q + a) * 9 + 3 * q + b], expected, 1e-6 * std::abs(expected) + 1e-15)
              << "law " << q << " (" << a << ", " << b << ")";
        }
    // phic_nf with m_nf: a group's phic and m are strongly correlated.
    const double c = laws.covariance[1 * 9 + 7] / std::sqrt(laws.covariance[1 * 9 + 1] * laws.covariance[7 * 9 + 7]);
    EXPECT_GT(std::abs(c), 0.3) << "correlation phic_nf - m_nf = " << c;
  }
}

// As DivergenceRecovery.ErrorsCoverTheTruthOverManyDraws: over many noise draws the
// pulls of honest errors fall inside 1 sigma 68.3 % and inside 2 sigma 95.4 % of the
// time; the bounds are binomial 0.1 % quantiles, for the joint fit (the method the
// workflow reports) and for the paper's two-stage procedure. The two-stage errors are
// scaled by the Birge ratio sqrt(max(1, chi2_red)) of a fit of 6 group values to 3
// parameters: with 3 degrees of freedom chi2_red often exceeds 1 by chance, and the
// max(1, .) never shrinks an error, so those intervals over-cover by design (about
// 79 % inside 1 sigma here). For them the upper bound is 90 % (errors at most ~1.6
// times too large), not the binomial one.
TEST_P(BinaryRecovery, ErrorsCoverTheTruthOverManyDraws) {
  const auto truth = GetParam();
  constexpr int kDraws = 200;
  struct Coverage {
    std::string name;
    bool birge_scaled = false;
    int within1 = 0, within2 = 0;
  };
  std::vector<Coverage> coverage;
  const auto count = [&](std::size_t slot, const std::string& name, bool birge_scaled, const Estimate& e,
                         double exact) {
    if (coverage.size() <= slot) coverage.resize(slot + 1);
    coverage[slot].name = name;
    coverage[slot].birge_scaled = birge_scaled;
    const double pull = std::abs(e.value - exact) / e.err;
    coverage[slot].within1 += pull < 1;
    coverage[slot].within2 += pull < 2;
  };
  for (std::uint64_t seed = 1; seed <= kDraws; ++seed) {
    std::mt19937_64 rng(5000 + seed);
    const auto fit = FitBinary(SynthesizeBinary(truth, {}, rng), {});
    ASSERT_EQ(fit.method, "joint") << "seed " << seed << ": " << fit.joint.reason;
    std::size_t slot = 0;
    for (const auto& [set_name, set] : {std::pair{"joint", &fit.joint.laws}, std::pair{"two-stage", &fit.two_stage}}) {
      for (const auto& [law, exact] : {std::pair{&set->phic, truth.phic}, std::pair{&set->k, truth.k},
                                       std::pair{&set->m, truth.m}}) {
        ASSERT_TRUE(law->determined) << set_name << " " << law->quantity << ", seed " << seed << ": " << law->reason;
        const std::string name = std::string(set_name) + " " + law->quantity;
        const bool birge_scaled = set == &fit.two_stage;
        count(slot++, name + "_f", birge_scaled, law->frictional, exact.frictional);
        count(slot++, name + "_nf", birge_scaled, law->frictionless, exact.frictionless);
        count(slot++, "b_" + name, birge_scaled, law->b, exact.b);
      }
    }
  }
  // Binomial(200, 0.683): 0.1 % and 99.9 % quantiles 116 and 156; Binomial(200, 0.954): 0.1 % quantile 181.
  for (const auto& c : coverage) {
    EXPECT_GE(c.within1, 116) << c.name << ": " << c.within1 << "/" << kDraws << " pulls inside 1 sigma (errors too small)";
    EXPECT_LE(c.within1, c.birge_scaled ? 180 : 156) << c.name << ": " << c.within1 << "/" << kDraws << " pulls inside 1 sigma (errors too large)";
    EXPECT_GE(c.within2, 181) << c.name << ": " << c.within2 << "/" << kDraws << " pulls inside 2 sigma";
  }
}
