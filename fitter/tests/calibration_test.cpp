// Calibration of the reported errors over noisy replicas: the pull
// (fit - truth) / err must have std in [0.7, 1.4] and |mean| < 0.3.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>
#include <random>

#include "dst/fitter/binary_fit.hpp"
#include "dst/fitter/clm_fit.hpp"
#include "dst/fitter/predict.hpp"
#include "dst/fitter/synthetic.hpp"

using namespace dst::fitter;

namespace {

constexpr int kReplicas = 200;

struct PullStats {
  std::vector<double> pulls;
  void add(double fit, double truth, double err) { pulls.push_back((fit - truth) / err); }
  double mean() const {
    double s = 0;
    for (double p : pulls) s += p;
    return s / pulls.size();
  }
  double std() const {
    const double mu = mean();
    double s = 0;
    for (double p : pulls) s += (p - mu) * (p - mu);
    return std::sqrt(s / (pulls.size() - 1));
  }
};

void expect_calibrated(const PullStats& s, const std::string& name) {
  ASSERT_GE(s.pulls.size(), kReplicas * 9 / 10u) << name << ": too many replicas not determined";
  EXPECT_GT(s.std(), 0.7) << name;
  EXPECT_LT(s.std(), 1.4) << name;
  EXPECT_LT(std::abs(s.mean()), 0.3) << name;
}

}  // namespace

TEST(Calibration, GroupFitErrorsWeightedAndUnweighted) {
  for (bool with_errors : {true, false}) {
    PullStats phic, m, log_k;
    std::mt19937_64 rng(12345);
    SyntheticBinaryOptions o;
    o.chi = {0.5};
    o.with_errors = with_errors;
    const BinaryTruth truth;
    for (int r = 0; r < kReplicas; ++r) {
      const auto g = synthesize_binary(truth, o, rng).front();
      const auto fit = fit_divergence("g", 0.5, 0, g.points, {});
      if (!fit.determined) continue;
      phic.add(fit.phic.value, truth.phic(0.5), fit.phic.err);
      m.add(fit.m.value, truth.m(0.5), fit.m.err);
      log_k.add(fit.log_k.value, std::log(truth.k(0.5)), fit.log_k.err);
    }
    const std::string tag = with_errors ? " (eta_err)" : " (no eta_err)";
    expect_calibrated(phic, "phic" + tag);
    expect_calibrated(m, "m" + tag);
    expect_calibrated(log_k, "log_k" + tag);
  }
}

// Errors in phi (as in our runs: a phi error of 0.0005-0.002 where phic - phi is
// 0.01-0.03; here 0.001 with the closest point 0.02 below phic): with effective
// variance the group fit's errors stay calibrated; with phi treated as exact the
// errors before the Birge ratio are too small (the pulls' spread is printed).
TEST(Calibration, GroupFitWithPhiErrorsIsCalibratedByEffectiveVariance) {
  SyntheticBinaryOptions o;
  o.chi = {0.5};
  o.closest_gap = 0.02;
  o.phi_noise = 1e-3;
  o.points_per_group = 12;
  const BinaryTruth truth;
  for (bool use_phi_errors : {true, false}) {
    PullStats phic, m, log_k, m_unscaled;
    std::mt19937_64 rng(4321);
    DivergenceOptions d;
    d.use_phi_errors = use_phi_errors;
    for (int r = 0; r < kReplicas; ++r) {
      const auto g = synthesize_binary(truth, o, rng).front();
      const auto fit = fit_divergence("g", 0.5, 0, g.points, d);
      if (!fit.determined) continue;
      EXPECT_EQ(fit.phi_errors_used, use_phi_errors);
      phic.add(fit.phic.value, truth.phic(0.5), fit.phic.err);
      m.add(fit.m.value, truth.m(0.5), fit.m.err);
      m_unscaled.add(fit.m.value, truth.m(0.5), fit.m.err / fit.solver.error_scale);
      log_k.add(fit.log_k.value, std::log(truth.k(0.5)), fit.log_k.err);
    }
    std::printf("phi errors %s: pull std phic %.2f m %.2f (before the Birge ratio %.2f) log_k %.2f\n",
                use_phi_errors ? "used" : "ignored", phic.std(), m.std(), m_unscaled.std(), log_k.std());
    if (use_phi_errors) {
      expect_calibrated(phic, "phic (effective variance)");
      expect_calibrated(m, "m (effective variance)");
      expect_calibrated(log_k, "log_k (effective variance)");
    } else {
      // The eta errors alone understate m's error; the Birge ratio sees the
      // excess scatter and recovers part of it, not all (chi^2 of 12 points is noisy).
      EXPECT_GT(m_unscaled.std(), 1.4) << "ignoring phi errors should understate the error of m";
      EXPECT_LT(m.std(), m_unscaled.std());
    }
  }
}

class CombinationCalibration : public ::testing::TestWithParam<bool> {};

TEST_P(CombinationCalibration, JointAndTwoStage) {
  const BinaryTruth truth;
  std::mt19937_64 rng(777);
  std::map<std::string, PullStats> pulls;
  SyntheticBinaryOptions options;
  options.with_errors = GetParam();
  for (int r = 0; r < kReplicas; ++r) {
    const auto fit = fit_binary(synthesize_binary(truth, options, rng), {});
    const std::pair<const char*, const CombinationSet*> sets[] = {{"joint", fit.joint.determined ? &fit.joint.laws : nullptr},
                                                                  {"two_stage", fit.two_stage.determined() ? &fit.two_stage : nullptr}};
    for (const auto& [method, set] : sets) {
      if (set == nullptr) continue;
      const std::string p = std::string(method) + ".";
      for (const auto& [name, law, t] : {std::tuple{"phic", &set->phic, truth.phic}, std::tuple{"k", &set->k, truth.k},
                                         std::tuple{"m", &set->m, truth.m}}) {
        pulls[p + name + "_f"].add(law->frictional.value, t.frictional, law->frictional.err);
        pulls[p + name + "_nf"].add(law->frictionless.value, t.frictionless, law->frictionless.err);
        pulls[p + "b_" + name].add(law->b.value, t.b, law->b.err);
      }
    }
  }
  ASSERT_EQ(pulls.size(), 18u);
  for (const auto& [name, stats] : pulls) {
    SCOPED_TRACE(name);
    RecordProperty(name + "_pull_std", std::to_string(stats.std()));
    expect_calibrated(stats, name);
  }
}

INSTANTIATE_TEST_SUITE_P(EtaErr, CombinationCalibration, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "with_eta_err" : "without_eta_err"; });

// CLM laws: chi_f joint fit (six parameters) and phi fit (k' with binary phic).
// The phi fit uses the measured chi_f as its regressor, so noise on chi_f
// biases it (errors in variables, not modelled): at chi_f noise 0.005 the pull
// of k'_f has mean -0.45; at 0.001 it is calibrated. The phi part therefore
// runs on tables with chi_f noise 0.001; the chi_f part on the default 0.005.
TEST(Calibration, ClmChiAndPhiErrors) {
  const ClmTruth truth;
  std::mt19937_64 rng(4242);
  SyntheticClmOptions o;
  o.fcl = {0.1, 0.3, 1.0, 3.0, 10.0};
  std::map<std::string, PullStats> pulls;
  const double chi_truth[6] = {truth.chi.ln_x1, truth.chi.p1, truth.chi.a2, truth.chi.c2, truth.chi.a3, truth.chi.c3};
  PhiFitOptions phi_options;
  phi_options.fixed_phic = truth.binary.phic;
  SyntheticClmOptions precise_chi = o;
  precise_chi.chi_noise = 0.001;
  for (int r = 0; r < kReplicas; ++r) {
    const auto chi = fit_chi(synthesize_clm(truth, o, rng));
    if (chi.method == "joint")
      for (int i = 0; i < 6; ++i) pulls["chi." + chi.joint.names[i]].add(chi.joint.params[i].value, chi_truth[i], chi.joint.params[i].err);
    const auto phi = fit_phi(synthesize_clm(truth, precise_chi, rng), phi_options);
    if (phi.determined) {
      pulls["phi.kprime_f"].add(phi.kprime_f.value, truth.kprime.frictional, phi.kprime_f.err);
      pulls["phi.kprime_nf"].add(phi.kprime_nf.value, truth.kprime.frictionless, phi.kprime_nf.err);
      pulls["phi.b_kprime"].add(phi.b_kprime.value, truth.kprime.b, phi.b_kprime.err);
    }
  }
  ASSERT_EQ(pulls.size(), 9u);
  for (const auto& [name, stats] : pulls) {
    SCOPED_TRACE(name);
    RecordProperty(name + "_pull_std", std::to_string(stats.std()));
    RecordProperty(name + "_pull_mean", std::to_string(stats.mean()));
    expect_calibrated(stats, name);
  }
}

// Stated errors three times smaller than the scatter (as when a run's blocking
// error misses fluctuations slower than the run): the unscaled pulls would
// have std ~3; the Birge ratio (covariance_scale) restores calibration and
// error_scale reports the factor. With honest errors error_scale stays near 1
// (the calibrations above hold with the same scaling).
TEST(Calibration, UnderstatedErrorsAreScaledByTheBirgeRatio) {
  constexpr double kUnderstatement = 3.0;
  const BinaryTruth truth;
  std::mt19937_64 rng(2468);
  SyntheticBinaryOptions o;
  o.chi = {0.5};
  PullStats phic, m, log_k, combination_b;
  double error_scale_sum = 0;
  int fits = 0;
  for (int r = 0; r < kReplicas; ++r) {
    auto g = synthesize_binary(truth, o, rng).front();
    for (auto& p : g.points) p.eta_err /= kUnderstatement;
    const auto fit = fit_divergence("g", 0.5, 0, g.points, {});
    if (!fit.determined) continue;
    ++fits;
    error_scale_sum += fit.solver.error_scale;
    phic.add(fit.phic.value, truth.phic(0.5), fit.phic.err);
    m.add(fit.m.value, truth.m(0.5), fit.m.err);
    log_k.add(fit.log_k.value, std::log(truth.k(0.5)), fit.log_k.err);
  }
  expect_calibrated(phic, "phic (understated eta_err)");
  expect_calibrated(m, "m (understated eta_err)");
  expect_calibrated(log_k, "log_k (understated eta_err)");
  ASSERT_GT(fits, 0);
  EXPECT_NEAR(error_scale_sum / fits, kUnderstatement, 0.5);

  // A combination law over 12 groups whose values scatter 3x their errors.
  const CombinationLaw law{0.78, 0.84, 2.0};
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int r = 0; r < kReplicas; ++r) {
    std::vector<CombinationPoint> points;
    for (int i = 0; i < 12; ++i) {
      const double chi = i / 11.0, sigma = 0.002;
      points.push_back({chi, law(chi) + kUnderstatement * sigma * unit(rng), sigma});
    }
    const auto fit = fit_combination("phic", points, Loss::none, 1.0);
    if (fit.determined) combination_b.add(fit.b.value, law.b, fit.b.err);
  }
  expect_calibrated(combination_b, "combination b (understated errors)");
}

// The prediction bands of `dst predict` over noisy replicas of the whole chain
// (binary fit -> CLM chi_f and phi fits -> draws): the one-sigma band of ln eta
// must contain the true ln eta about 68 % of the time. The bounds [0.5, 0.9]
// leave room for the correlations the draws ignore (between the laws) and for
// the replicas' points being correlated (4 points per replica), and still fail
// a band that is too narrow (a missing source) or much too wide.
class PredictionBandCalibration : public ::testing::TestWithParam<bool> {};

TEST_P(PredictionBandCalibration, CoversTheTruth) {
  const ClmTruth truth;
  const PredictionModel exact{truth.binary.phic, truth.binary.k, truth.binary.m, truth.binary.phic,
                              truth.kprime,      truth.phi_exponent, truth.chi, {}, {}, false};
  std::mt19937_64 rng(2718);
  BinaryFitOptions binary_options;
  binary_options.joint = GetParam();
  SyntheticClmOptions chi_options;
  chi_options.fcl = {0.1, 0.3, 1.0, 3.0, 10.0};
  SyntheticClmOptions phi_options = chi_options;
  phi_options.chi_noise = 0.001;  // errors in variables, as in ClmChiAndPhiErrors
  const std::vector<double> J{1e-3, 1e-2};
  const CurveSpec curves[] = {{PredictionProtocol::const_fcl_pd, 0.3}, {PredictionProtocol::const_fcl_pd, 3.0}};
  int inside = 0, checked = 0;
  double actual2 = 0, band2 = 0;
  for (int r = 0; r < 60; ++r) {
    const auto binary = fit_binary(synthesize_binary(truth.binary, {}, rng), binary_options);
    const auto laws = prediction_laws(binary);
    const auto chi = fit_chi(synthesize_clm(truth, chi_options, rng));
    if (!laws.complete() || laws.phic->form != ChiLawForm::combination || chi.method == "none") continue;
    ASSERT_EQ(binary.method, GetParam() ? "joint" : "two_stage");
    ASSERT_EQ(laws.covariance.size(), 81u);
    PhiFitOptions po;
    po.fixed_phic = laws.phic->combination;
    const auto phi = fit_phi(synthesize_clm(truth, phi_options, rng), po);
    if (!phi.determined) continue;
    PredictionModel model{*laws.phic, *laws.k,           *laws.m,   laws.phic->combination,
                          phi.kprime_law, truth.phi_exponent, chi.model, chi.model_covariance, laws.covariance, true};
    const auto draws = draw_models(model, 200, 1000 + r, nullptr);
    for (const auto& spec : curves) {
      auto curve = predict_curve(model, spec, J);
      add_bands(curve, draws);
      const auto reference = predict_curve(exact, spec, J);
      for (std::size_t i = 0; i < J.size(); ++i) {
        const auto &p = curve.points[i], &t = reference.points[i];
        if (!p.valid || !t.valid) continue;
        const double d = std::log(p.eta) - std::log(t.eta);
        ++checked;
        inside += std::abs(d) <= p.ln_eta_err;
        actual2 += d * d;
        band2 += p.ln_eta_err * p.ln_eta_err;
      }
    }
  }
  ASSERT_GE(checked, 200);
  const double coverage = static_cast<double>(inside) / checked;
  RecordProperty("coverage", std::to_string(coverage));
  std::printf("one-sigma prediction band covers the truth in %d of %d points (%.2f); rms error %.4f, rms band %.4f\n",
              inside, checked, coverage, std::sqrt(actual2 / checked), std::sqrt(band2 / checked));
  EXPECT_GT(coverage, 0.5);
  EXPECT_LT(coverage, 0.9);
}

INSTANTIATE_TEST_SUITE_P(BinaryMethod, PredictionBandCalibration, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "joint" : "two_stage"; });
