// Prediction along protocols (paper Eqs. eta-J and D).
#include <gtest/gtest.h>

#include <cmath>

#include "dst/fitter/predict.hpp"
#include "dst/fitter/synthetic.hpp"

using namespace dst::fitter;

namespace {
PredictionModel truth_model() {
  const ClmTruth t;
  return {t.binary.phic, t.binary.k, t.binary.m, t.binary.phic, t.kprime, t.phi_exponent, t.chi};
}
void expect_same_curve(const Curve& a, const Curve& b, double rel) {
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
  const auto model = truth_model();
  const auto J = log_spaced(1e-5, 1e-1, 50);
  for (double D : {0.1, 1.0, 7.0}) {
    // alpha = 0: f_cl/Pd = D (J/J0)^0 = D exactly.
    expect_same_curve(predict_curve(model, {Protocol::d_family, 0.0, D, 1e-3}, J),
                      predict_curve(model, {Protocol::const_fcl_pd, D}, J), 0.0);
  }
}

TEST(Predict, DFamilyAlphaMinusOneIsConstantFclGd) {
  const auto model = truth_model();
  const auto J = log_spaced(1e-5, 1e-1, 50);
  // alpha = -1: f_cl/Pd = D J / J0 = fcl_gd J with fcl_gd = D / J0. With J0 a
  // power of two both products round identically: the same numbers, bit for bit.
  expect_same_curve(predict_curve(model, {Protocol::d_family, -1.0, 1.0, 0.0009765625}, J),
                    predict_curve(model, {Protocol::const_fcl_gd, 1024.0}, J), 0.0);
  // With the paper's J0 = 1e-3 they agree to rounding.
  expect_same_curve(predict_curve(model, {Protocol::d_family, -1.0, 1.0, 1e-3}, J),
                    predict_curve(model, {Protocol::const_fcl_gd, 1000.0}, J), 1e-12);
}

TEST(Predict, DZeroAndInfinityAreFrictionalAndFrictionless) {
  const auto model = truth_model();
  const auto J = log_spaced(1e-5, 1e-1, 30);
  const auto frictional = predict_curve(model, {Protocol::d_family, 0.5, 0.0, 1e-3}, J);
  const auto frictionless = predict_curve(model, {Protocol::d_family, 0.5, INFINITY, 1e-3}, J);
  for (std::size_t i = 0; i < J.size(); ++i) {
    EXPECT_EQ(frictional.points[i].chi_f, 1.0);
    EXPECT_EQ(frictionless.points[i].chi_f, 0.0);
    const double phi_f = model.phic.frictional + model.kprime.frictional * std::pow(J[i], model.phi_exponent);
    EXPECT_DOUBLE_EQ(frictional.points[i].phi, phi_f);
    EXPECT_DOUBLE_EQ(frictional.points[i].eta,
                     model.k.frictional * std::pow(model.phic.frictional - phi_f, -model.m.frictional));
  }
  EXPECT_FALSE(frictional.along_curve_applicable);
  EXPECT_TRUE(frictional.cusps.empty());
  EXPECT_TRUE(frictionless.cusps.empty());
}

TEST(Predict, HighFclGdHasCuspAndNegativeCompressibility) {
  const auto model = truth_model();
  const auto J = log_spaced(1e-5, 1e-1, 200);
  const auto high = predict_curve(model, {Protocol::const_fcl_gd, 1000.0}, J);
  bool phi_turning = false;
  for (const auto& c : high.cusps) phi_turning = phi_turning || c.kind == "phi_turning";
  EXPECT_TRUE(phi_turning);
  EXPECT_FALSE(high.negative_compressibility.empty());
  EXPECT_FALSE(high.phi_falls_as_P_rises.empty());
  const auto low = predict_curve(model, {Protocol::const_fcl_gd, 10.0}, J);
  EXPECT_TRUE(low.cusps.empty());
  EXPECT_TRUE(low.phi_falls_as_P_rises.empty());
  // Constant f_cl/Pd: P is constant along the curve.
  EXPECT_FALSE(predict_curve(model, {Protocol::const_fcl_pd, 1.0}, J).along_curve_applicable);
}

TEST(Predict, PhiAbovePhicIsFlaggedNotComputed) {
  auto model = truth_model();
  model.phi_phic = {0.86, 0.90, 2.0};  // phi model's phic above the divergence law's
  const auto curve = predict_curve(model, {Protocol::const_fcl_pd, 1.0}, log_spaced(1e-5, 1e-1, 40));
  EXPECT_GT(curve.invalid_points, 0);
  for (const auto& p : curve.points) {
    if (!p.valid) {
      EXPECT_TRUE(std::isnan(p.eta));
    }
  }
  EXPECT_EQ(curves_json({curve})["curves"][0]["invalid_points"], curve.invalid_points);
}

TEST(Predict, LoadRejectsMissingKeys) {
  nlohmann::json fit{{"schema", "dst.fit"}, {"phic_f", {{"value", 0.78}}}};
  try {
    load_prediction_model(fit, "FIT.json");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "FIT.json: key 'phic_nf': missing");
  }
  fit["phic_nf"] = {{"value", nullptr}};
  EXPECT_THROW(load_prediction_model(fit, "FIT.json"), std::invalid_argument);
}

TEST(Predict, BadGridRejected) {
  EXPECT_THROW(log_spaced(0.0, 1.0, 10), std::invalid_argument);
  EXPECT_THROW(log_spaced(1e-3, 1e-4, 10), std::invalid_argument);
}
