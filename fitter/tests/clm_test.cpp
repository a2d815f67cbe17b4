// CLM fits: chi_f(f_cl/Pd, J) (paper Eq. chi_f) and phi(chi_f, J) (Eq. phi).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dst/fitter/clm_fit.hpp"
#include "dst/fitter/synthetic.hpp"

using namespace dst::fitter;

TEST(ChiFit, GroupRecoversShape) {
  const ClmTruth truth;
  std::mt19937_64 rng(3);
  SyntheticClmOptions o;
  o.fcl = {1.0};
  o.points_per_group = 16;
  const auto rows = SynthesizeClm(truth, o, rng);
  const auto fit = FitChiGroup("1", 1.0, rows);
  ASSERT_TRUE(fit.determined) << fit.reason;
  const auto shape = truth.chi.Shape(1.0);
  EXPECT_LT(std::abs(fit.k1.value - shape.k1), 3 * fit.k1.err);
  EXPECT_LT(std::abs(fit.k2.value - shape.k2), 3 * fit.k2.err);
  EXPECT_LT(std::abs(fit.ln_k3.value - std::log(shape.k3)), 3 * fit.ln_k3.err);
}

TEST(ChiFit, JointRecoversSmoothLaws) {
  const ClmTruth truth;
  std::mt19937_64 rng(4);
  SyntheticClmOptions o;
  o.fcl = {0.1, 0.3, 1.0, 3.0, 10.0};
  const auto fit = FitChi(SynthesizeClm(truth, o, rng));
  ASSERT_EQ(fit.method, "joint") << fit.joint.reason;
  const double t[6] = {truth.chi.ln_x1, truth.chi.p1, truth.chi.a2, truth.chi.c2, truth.chi.a3, truth.chi.c3};
  for (int i = 0; i < 6; ++i)
    EXPECT_LT(std::abs(fit.joint.params[i].value - t[i]), 3 * fit.joint.params[i].err) << fit.joint.names[i];
}

TEST(ChiFit, FlatGroupNotDetermined) {
  // chi_f = 1 at every J (f_cl tiny): k2 and k3 are not identifiable.
  std::vector<ClmRow> rows;
  for (int i = 0; i < 10; ++i) rows.push_back({0.001, std::pow(10.0, -4 + 0.3 * i), 1.0, 0.77, 100});
  const auto fit = FitChiGroup("0.001", 0.001, rows);
  EXPECT_FALSE(fit.determined);
  EXPECT_FALSE(fit.reason.empty());
}

TEST(ChiFit, OneGroupLawsNotDetermined) {
  std::mt19937_64 rng(4);
  SyntheticClmOptions o;
  o.fcl = {1.0};
  const auto fit = FitChi(SynthesizeClm({}, o, rng));
  EXPECT_EQ(fit.method, "none");
  EXPECT_FALSE(fit.k1_law.determined);
}

TEST(PhiFit, RecoversKprimeWithBinaryPhic) {
  const ClmTruth truth;
  std::mt19937_64 rng(8);
  const auto rows = SynthesizeClm(truth, {}, rng);
  PhiFitOptions o;
  o.fixed_phic = truth.binary.phic;
  const auto fit = FitPhi(rows, o);
  ASSERT_TRUE(fit.determined) << fit.reason;
  EXPECT_EQ(fit.phic_source, "binary");
  EXPECT_LT(std::abs(fit.kprime_f.value - truth.kprime.frictional), 3 * fit.kprime_f.err);
  EXPECT_LT(std::abs(fit.kprime_nf.value - truth.kprime.frictionless), 3 * fit.kprime_nf.err);
  EXPECT_LT(std::abs(fit.b_kprime.value - truth.kprime.b), 3 * fit.b_kprime.err);
  EXPECT_DOUBLE_EQ(fit.exponent.value, 0.45);
  EXPECT_TRUE(std::isnan(fit.exponent.err));  // fixed, not fitted
}

TEST(PhiFit, FitsExponentOnRequest) {
  ClmTruth truth;
  truth.phi_exponent = 0.55;
  std::mt19937_64 rng(9);
  const auto rows = SynthesizeClm(truth, {}, rng);
  PhiFitOptions o;
  o.fixed_phic = truth.binary.phic;
  o.fit_exponent = true;
  const auto fit = FitPhi(rows, o);
  ASSERT_TRUE(fit.determined) << fit.reason;
  EXPECT_LT(std::abs(fit.exponent.value - 0.55), 3 * fit.exponent.err);
}

TEST(PhiFit, NonMonotonicKprimeFallsBackToPiecewiseLinear) {
  // As in our CLM data: k' about -0.85 over most of chi_f, -0.4 at chi_f -> 0,
  // which no k'_f chi^b + k'_nf (1 - chi^b) follows.
  const ClmTruth truth;
  const auto kprime = InterpolatedLaw({{0.0, -0.40, kNaN}, {0.25, -0.75, kNaN}, {0.5, -0.90, kNaN},
                                        {0.75, -0.87, kNaN}, {1.0, -0.83, kNaN}}, "truth");
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 5e-4);
  std::vector<ClmRow> rows;
  for (int i = 0; i < 120; ++i) {
    ClmRow r;
    r.chi_f = (i % 40 + 0.5) / 40.0;
    r.J = std::pow(10.0, -4.0 + 3.0 * (i / 40) / 2.0);
    r.phi = truth.binary.phic(r.chi_f) + kprime(r.chi_f) * std::pow(r.J, 0.45) + noise(rng);
    r.phi_err = 5e-4;
    r.fcl = 1.0;
    rows.push_back(r);
  }
  PhiFitOptions o;
  o.fixed_phic = truth.binary.phic;
  const auto fit = FitPhi(rows, o);
  ASSERT_TRUE(fit.determined) << fit.reason;
  ASSERT_EQ(fit.kprime_law.form, ChiLawForm::kInterpolated);
  EXPECT_FALSE(fit.combination_reason.empty());
  ASSERT_EQ(fit.kprime_law.knots.size(), kprime.knots.size());
  for (std::size_t j = 0; j < kprime.knots.size(); ++j) {
    const auto& k = fit.kprime_law.knots[j];
    EXPECT_EQ(k.chi, kprime.knots[j].chi);
    EXPECT_LT(std::abs(k.y - kprime.knots[j].y), 4 * k.err) << "knot " << j;
  }
  const auto j = ToJson(fit);
  EXPECT_EQ(j["kprime_law"]["form"], "interpolated");
  EXPECT_FALSE(j.contains("kprime_f"));
}

TEST(ClmTable, MissingFclColumn) {
  const auto t = Table::Parse("J,chi_f,phi,eta\n1e-3,0.5,0.8,100\n", "clm.csv");
  try {
    ReadClmRows(t, "fcl");
    FAIL() << "no error";
  } catch (const TableError& e) {
    EXPECT_STREQ(e.what(), "clm.csv:1:1: column 'fcl': missing");
  }
}
