// Prediction along protocols (paper Eqs. eta-J and D).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "dst/fitter/predict.hpp"
#include "dst/fitter/synthetic.hpp"

using namespace dst::fitter;

namespace {

// The prediction protocols name themselves with the family protocols' keywords
// (one table, dst/common/protocol.hpp): each parses back to itself, and a family
// protocol with no prediction (const_phi) is refused naming the ones there are.
TEST(PredictionProtocol, NamesAreTheFamilyProtocolKeywords) {
  for (const auto& [prediction, family] : kPredictionProtocols) {
    EXPECT_EQ(ProtocolName(prediction), dst::KeywordOf(family));
    EXPECT_EQ(ParseProtocol(ProtocolName(prediction)), prediction);
    EXPECT_EQ(FamilyProtocol(prediction), family);
  }
  EXPECT_EQ(ProtocolName(PredictionProtocol::kConstFclGd), "const_fcl_gd");
  try {
    ParseProtocol("const_phi");
    FAIL() << "const_phi has no prediction";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--protocol: 'const_phi' is not one of const_fcl_pd, const_fcl_gd, d_family");
  }
}
PredictionModel TruthModel() {
  const ClmTruth t;
  return {t.binary.phic, t.binary.k, t.binary.m, t.binary.phic, t.kprime, t.phi_exponent, t.chi, {}, {}, false};
}
void ExpectSameCurve(const Curve& a, const Curve& b, double rel) {
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    const auto &p = a.points[i], &q = b.points[i];
    if (rel == 0) {
      EXPECT_EQ(p.fcl, q.fcl);
      EXPECT_EQ(p.chi_f, q.chi_f);
      EXPECT_EQ(p.phi, q.phi);
      EXPECT_EQ(p.eta, q.eta);
    } else {
      EXPECT_NEAR(p.fcl, q.fcl, rel * q.fcl);
      EXPECT_NEAR(p.chi_f, q.chi_f, rel * std::abs(q.chi_f));
      EXPECT_NEAR(p.phi, q.phi, rel * q.phi);
      EXPECT_NEAR(p.eta, q.eta, rel * q.eta);
    }
  }
}
}  // namespace

TEST(Predict, DFamilyAlphaZeroIsConstantFclPd) {
  const auto model = TruthModel();
  const auto J = LogSpaced(1e-5, 1e-1, 50);
  for (double D : {0.1, 1.0, 7.0}) {
    // alpha = 0: f_cl/Pd = D (J/J0)^0 = D exactly.
    ExpectSameCurve(PredictCurve(model, {PredictionProtocol::kDFamily, 0.0, D, 1e-3}, J),
                      PredictCurve(model, {PredictionProtocol::kConstFclPd, D}, J), 0.0);
  }
}

TEST(Predict, DFamilyAlphaMinusOneIsConstantFclGd) {
  const auto model = TruthModel();
  const auto J = LogSpaced(1e-5, 1e-1, 50);
  // alpha = -1: f_cl/Pd = D J / J0 = fcl_gd J with fcl_gd = D / J0. With J0 a
  // power of two both products round identically: the same numbers, bit for bit.
  ExpectSameCurve(PredictCurve(model, {PredictionProtocol::kDFamily, -1.0, 1.0, 0.0009765625}, J),
                    PredictCurve(model, {PredictionProtocol::kConstFclGd, 1024.0}, J), 0.0);
  // With the paper's J0 = 1e-3 they agree to rounding.
  ExpectSameCurve(PredictCurve(model, {PredictionProtocol::kDFamily, -1.0, 1.0, 1e-3}, J),
                    PredictCurve(model, {PredictionProtocol::kConstFclGd, 1000.0}, J), 1e-12);
}

TEST(Predict, DZeroAndInfinityAreFrictionalAndFrictionless) {
  const auto model = TruthModel();
  const auto J = LogSpaced(1e-5, 1e-1, 30);
  const auto frictional = PredictCurve(model, {PredictionProtocol::kDFamily, 0.5, 0.0, 1e-3}, J);
  const auto frictionless = PredictCurve(model, {PredictionProtocol::kDFamily, 0.5, INFINITY, 1e-3}, J);
  for (std::size_t i = 0; i < J.size(); ++i) {
    EXPECT_EQ(frictional.points[i].chi_f, 1.0);
    EXPECT_EQ(frictionless.points[i].chi_f, 0.0);
    const double phic_f = model.phic.combination.frictional;
    const double phi_f = phic_f + model.kprime.combination.frictional * std::pow(J[i], model.phi_exponent);
    EXPECT_DOUBLE_EQ(frictional.points[i].phi, phi_f);
    EXPECT_DOUBLE_EQ(frictional.points[i].eta, model.k.combination.frictional *
                                                   std::pow(phic_f - phi_f, -model.m.combination.frictional));
  }
  EXPECT_FALSE(frictional.along_curve_applicable);
  EXPECT_TRUE(frictional.cusps.empty());
  EXPECT_TRUE(frictionless.cusps.empty());
}

TEST(Predict, HighFclGdHasCuspAndNegativeCompressibility) {
  const auto model = TruthModel();
  const auto J = LogSpaced(1e-5, 1e-1, 200);
  const auto high = PredictCurve(model, {PredictionProtocol::kConstFclGd, 1000.0}, J);
  bool phi_turning = false;
  for (const auto& c : high.cusps) phi_turning = phi_turning || c.kind == "phi_turning";
  EXPECT_TRUE(phi_turning);
  EXPECT_FALSE(high.negative_compressibility.empty());
  EXPECT_FALSE(high.phi_falls_as_P_rises.empty());
  const auto low = PredictCurve(model, {PredictionProtocol::kConstFclGd, 10.0}, J);
  EXPECT_TRUE(low.cusps.empty());
  EXPECT_TRUE(low.phi_falls_as_P_rises.empty());
  // Constant f_cl/Pd: P is constant along the curve.
  EXPECT_FALSE(PredictCurve(model, {PredictionProtocol::kConstFclPd, 1.0}, J).along_curve_applicable);
}

TEST(Predict, PhiAbovePhicIsFlaggedNotComputed) {
  auto model = TruthModel();
  model.phi_phic = {0.86, 0.90, 2.0};  // phi model's phic above the divergence law's
  const auto curve = PredictCurve(model, {PredictionProtocol::kConstFclPd, 1.0}, LogSpaced(1e-5, 1e-1, 40));
  EXPECT_GT(curve.invalid_points, 0);
  for (const auto& p : curve.points) {
    if (!p.valid) {
      EXPECT_TRUE(std::isnan(p.eta));
    }
  }
  EXPECT_EQ(CurvesJson({curve})["curves"][0]["invalid_points"], curve.invalid_points);
}

TEST(Predict, LoadRejectsMissingKeys) {
  nlohmann::json fit{{"schema", "dst.fit"}, {"phic_f", {{"value", 0.78}}}};
  try {
    LoadPredictionModel(fit, "FIT.json");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "FIT.json: key 'phic_nf': missing");
  }
  fit["phic_nf"] = {{"value", nullptr}};
  EXPECT_THROW(LoadPredictionModel(fit, "FIT.json"), std::invalid_argument);
}

TEST(Predict, BadGridRejected) {
  EXPECT_THROW(LogSpaced(0.0, 1.0, 10), std::invalid_argument);
  EXPECT_THROW(LogSpaced(1e-3, 1e-4, 10), std::invalid_argument);
}

TEST(ChiLaw, InterpolationHitsKnotsAndIsLinearBetween) {
  const auto law = InterpolatedLaw({{1.0, 1.8, 0.02}, {0.0, 1.9, 0.02}, {0.5, 1.6, 0.02}}, "test");
  EXPECT_EQ(law.form, ChiLawForm::kInterpolated);
  EXPECT_EQ(law(0.0), 1.9);
  EXPECT_EQ(law(0.5), 1.6);
  EXPECT_EQ(law(1.0), 1.8);
  EXPECT_DOUBLE_EQ(law(0.25), 1.75);
  EXPECT_DOUBLE_EQ(law(0.75), 1.7);
  EXPECT_EQ(law(-0.1), 1.9);  // constant beyond the end knots
  EXPECT_EQ(law(1.2), 1.8);
  EXPECT_THROW(InterpolatedLaw({{0.5, 1.0, kNaN}}, ""), std::invalid_argument);
  EXPECT_THROW(InterpolatedLaw({{0.5, 1.0, kNaN}, {0.5, 2.0, kNaN}}, ""), std::invalid_argument);
}

TEST(ChiLaw, JsonRoundTripAndErrorsNameTheKey) {
  const ChiLaw combination(CombinationLaw{0.78, 0.84, 2.0}, "two_stage");
  const auto interpolated = InterpolatedLaw({{0.0, 1.9, 0.02}, {1.0, 1.8, kNaN}}, "why");
  for (const ChiLaw& law : {combination, interpolated}) {
    const ChiLaw back = ChiLawFromJson(ToJson(law), "FIT.json", "laws.m");
    EXPECT_EQ(back.form, law.form);
    for (double chi : {0.0, 0.3, 0.7, 1.0}) EXPECT_EQ(back(chi), law(chi));
  }
  auto j = ToJson(interpolated);
  j["knots"][1].erase("chi");
  try {
    ChiLawFromJson(j, "FIT.json", "laws.m");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "FIT.json: key 'laws.m.knots[1].chi': missing");
  }
  j = ToJson(combination);
  j["form"] = "spline";
  EXPECT_THROW(ChiLawFromJson(j, "FIT.json", "laws.m"), std::invalid_argument);
}

TEST(Predict, LoadPrefersTheLawsSection) {
  // Top-level m undetermined (null), laws.m interpolated: the model uses laws.
  const ClmTruth t;
  nlohmann::json fit{{"schema", "dst.fit"}, {"m_f", {{"value", nullptr}}}};
  fit["laws"] = {{"complete", true},
                 {"phic", ToJson(ChiLaw(t.binary.phic, "two_stage"))},
                 {"k", ToJson(ChiLaw(t.binary.k, "two_stage"))},
                 {"m", ToJson(InterpolatedLaw({{0.0, 1.9, kNaN}, {0.5, 1.6, kNaN}, {1.0, 1.8, kNaN}}, "U-shaped"))}};
  fit["phi_model"] = {{"kprime_f", t.kprime.frictional}, {"kprime_nf", t.kprime.frictionless},
                      {"b_kprime", t.kprime.b}, {"phic_f", t.binary.phic.frictional},
                      {"phic_nf", t.binary.phic.frictionless}, {"b_phic", t.binary.phic.b},
                      {"exponent", t.phi_exponent}};
  fit["chi_f_model"]["model"] = {{"ln_x1", t.chi.ln_x1}, {"p1", t.chi.p1}, {"a2", t.chi.a2},
                                 {"c2", t.chi.c2},       {"a3", t.chi.a3}, {"c3", t.chi.c3}};
  const auto model = LoadPredictionModel(fit, "FIT.json");
  EXPECT_EQ(model.m.form, ChiLawForm::kInterpolated);
  EXPECT_EQ(model.m(0.5), 1.6);
  EXPECT_EQ(model.phic(0.3), t.binary.phic(0.3));
  // The model predicts with the interpolated m: finite eta below phic.
  const auto curve = PredictCurve(model, {PredictionProtocol::kConstFclPd, 0.1}, LogSpaced(1e-4, 1e-1, 20));
  for (const auto& p : curve.points) {
    if (p.valid) {
      EXPECT_NEAR(std::log(p.eta), std::log(model.k(p.chi_f)) - model.m(p.chi_f) * std::log(model.phic(p.chi_f) - p.phi), 1e-12);
    }
  }
}

// ---- Prediction bands (DrawModels / AddBands) ----

namespace {
const CurveSpec kFrictionless{PredictionProtocol::kDFamily, 0.0, std::numeric_limits<double>::infinity(), 1e-3};
}  // namespace

TEST(PredictBands, WithoutCovariancesNothingIsDrawnAndTheBandIsLeftUnknown) {
  const auto model = TruthModel();
  PredictionUncertainty report;
  const auto draws = DrawModels(model, 20, 7, &report);
  EXPECT_TRUE(draws.empty());
  EXPECT_EQ(report.samples, 0);
  EXPECT_TRUE(report.drawn.empty());
  EXPECT_EQ(report.fixed.size(), 6u);  // four laws, chi_f, phi_model.phic
  auto curve = PredictCurve(model, {PredictionProtocol::kConstFclPd, 0.3}, LogSpaced(1e-4, 1e-1, 12));
  AddBands(curve, draws);
  for (const auto& p : curve.points) {
    EXPECT_TRUE(std::isnan(p.eta_lo));  // never a zero-width band
    EXPECT_TRUE(std::isnan(p.ln_eta_err));
  }
}

// Held laws leave the band to the drawn ones: with only m drawn at zero
// covariance the band collapses onto the curve.
TEST(PredictBands, ZeroCovarianceGivesTheCurveItself) {
  auto model = TruthModel();
  model.m.covariance.assign(9, 0.0);
  auto curve = PredictCurve(model, {PredictionProtocol::kConstFclPd, 0.3}, LogSpaced(1e-4, 1e-1, 12));
  AddBands(curve, DrawModels(model, 20, 7, nullptr));
  for (const auto& p : curve.points) {
    EXPECT_NEAR(p.eta_lo, p.eta, 1e-13 * p.eta);  // exp(ln eta): equal to rounding
    EXPECT_NEAR(p.eta_hi, p.eta, 1e-13 * p.eta);
    EXPECT_EQ(p.ln_eta_err, 0.0);
    EXPECT_EQ(p.phi_lo, p.phi);
  }
}

// On the frictionless curve chi_f = 0 exactly, so ln eta = ln k_nf - m_nf ln(gap)
// with gap = -k'_nf J^e independent of phic (Eq. phi uses the same phic): the
// delta method gives sigma_ln_eta^2 = (sigma_k/k_nf)^2 + (ln gap)^2 sigma_m^2.
TEST(PredictBands, SmallCovariancesGiveTheDeltaMethodSpread) {
  auto model = TruthModel();
  const double sk = 0.01 * model.k.combination.frictionless, sm = 0.01;
  model.k.covariance = {0, 0, 0, 0, sk * sk, 0, 0, 0, 0};
  model.m.covariance = {0, 0, 0, 0, sm * sm, 0, 0, 0, 0};
  const auto draws = DrawModels(model, 4000, 11, nullptr);
  auto curve = PredictCurve(model, kFrictionless, LogSpaced(1e-4, 1e-1, 7));
  AddBands(curve, draws);
  for (const auto& p : curve.points) {
    ASSERT_TRUE(p.valid);
    const double gap = model.phic(0.0) - p.phi;
    const double expected = std::hypot(sk / model.k.combination.frictionless, std::log(gap) * sm);
    EXPECT_NEAR(p.ln_eta_err, expected, 0.05 * expected) << "J = " << p.J;
    EXPECT_LT(p.eta_lo, p.eta);
    EXPECT_GT(p.eta_hi, p.eta);
  }
}

// chi_f's six numbers: the band of chi_f follows d chi_f / d a2 * sigma(a2).
TEST(PredictBands, ChiCovariancePropagatesToChiF) {
  auto model = TruthModel();
  const double sa = 0.02;
  model.chi_covariance.assign(36, 0.0);
  model.chi_covariance[2 * 6 + 2] = sa * sa;  // a2
  const auto draws = DrawModels(model, 4000, 3, nullptr);
  auto curve = PredictCurve(model, {PredictionProtocol::kConstFclPd, 0.3}, LogSpaced(1e-3, 1e-1, 5));
  AddBands(curve, draws);
  for (const auto& p : curve.points) {
    ChiModel up = model.chi, down = model.chi;
    up.a2 += 1e-6;
    down.a2 -= 1e-6;
    const double slope = (up(p.fcl, p.J) - down(p.fcl, p.J)) / 2e-6;
    const double expected = std::abs(slope) * sa;
    EXPECT_NEAR((p.chi_f_hi - p.chi_f_lo) / 2, expected, 0.06 * expected) << "J = " << p.J;
  }
}

TEST(PredictBands, ScalingTheCovarianceScalesTheBand) {
  auto model = TruthModel();
  model.m.covariance = {1e-4, 0, 0, 0, 2e-4, 0, 0, 0, 0};
  auto wide = model;
  for (double& c : wide.m.covariance) c *= 4;
  const auto J = LogSpaced(1e-4, 1e-2, 5);
  auto a = PredictCurve(model, {PredictionProtocol::kConstFclPd, 1.0}, J), b = a;
  AddBands(a, DrawModels(model, 3000, 5, nullptr));
  AddBands(b, DrawModels(wide, 3000, 5, nullptr));
  for (std::size_t i = 0; i < J.size(); ++i)
    EXPECT_NEAR(b.points[i].ln_eta_err / a.points[i].ln_eta_err, 2.0, 0.03);  // same draws, doubled: exactly 2 to first order
}

TEST(PredictBands, OneSeedOneResultAnotherSeedAnother) {
  auto model = TruthModel();
  model.phic.covariance = {1e-6, 0, 0, 0, 1e-6, 0, 0, 0, 0.01};
  model.phi_phic_is_phic = true;
  PredictionUncertainty report;
  const auto a = DrawModels(model, 50, 9, &report), b = DrawModels(model, 50, 9, nullptr),
             c = DrawModels(model, 50, 10, nullptr);
  EXPECT_NE(std::find(report.drawn.begin(), report.drawn.end(), "laws.phic"), report.drawn.end());
  ASSERT_EQ(a.size(), 50u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].phic.combination.frictional, b[i].phic.combination.frictional);
    EXPECT_EQ(a[i].phic.combination.b, b[i].phic.combination.b);
    EXPECT_GT(a[i].phic.combination.b, 0);                                // drawn in ln b
    EXPECT_EQ(a[i].phi_phic.frictional, a[i].phic.combination.frictional);  // drawn together
  }
  EXPECT_NE(a[0].phic.combination.frictional, c[0].phic.combination.frictional);
}

// A draw with phi >= phic is jammed: its eta is infinite, so when more than
// 15.87 % of the draws jam the upper band is inf (never a finite number that
// ignores them).
TEST(PredictBands, JammedDrawsOpenTheUpperBand) {
  auto model = TruthModel();
  const auto J = LogSpaced(1e-4, 1e-1, 5);
  const double gap = model.phic(0.0) - PredictCurve(model, kFrictionless, J).points.front().phi;
  // k'_nf (gap / J^e below zero) drawn with sigma four times that: about 40 %
  // of the draws have k'_nf > 0, i.e. phi above phic, at J = 1e-4.
  const double s = 4 * gap / std::pow(1e-4, model.phi_exponent);
  model.kprime.covariance = {0, 0, 0, 0, s * s, 0, 0, 0, 0};
  auto curve = PredictCurve(model, kFrictionless, J);
  AddBands(curve, DrawModels(model, 400, 2, nullptr));
  EXPECT_TRUE(std::isinf(curve.points.front().eta_hi));
  EXPECT_TRUE(std::isinf(curve.points.front().ln_eta_err));
  EXPECT_TRUE(std::isfinite(curve.points.front().eta_lo));
}

TEST(PredictBands, CovarianceRoundTripsAndBadOnesNameTheKey) {
  ChiLaw law(CombinationLaw{0.8, 0.85, 2.0}, "two_stage");
  law.covariance = {1e-4, 1e-6, 0.001, 1e-6, 1e-5, 0.002, 0.001, 0.002, 0.09};
  const auto back = ChiLawFromJson(ToJson(law), "fit.json", "laws.phic");
  EXPECT_EQ(back.covariance, law.covariance);
  auto bad = ToJson(law);
  bad["covariance"] = {1.0, 2.0};
  try {
    ChiLawFromJson(bad, "fit.json", "laws.phic");
    FAIL() << "a 2-number covariance of a 3-parameter law was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fit.json: key 'laws.phic.covariance'"), std::string::npos) << e.what();
  }
  bad["covariance"] = {1e-4, 1e-6, 0.001, 1e-6, 1e-5, 0.002, 0.5, 0.002, 0.09};
  EXPECT_THROW(ChiLawFromJson(bad, "fit.json", "laws.phic"), std::invalid_argument);  // not symmetric
}
