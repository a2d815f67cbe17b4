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
  void Add(double fit, double truth, double err) { pulls.push_back((fit - truth) / err); }
  double Mean() const {
    double s = 0;
    for (double p : pulls) s += p;
    return s / pulls.size();
  }
  double Std() const {
    const double mu = Mean();
    double s = 0;
    for (double p : pulls) s += (p - mu) * (p - mu);
    return std::sqrt(s / (pulls.size() - 1));
  }
};

void ExpectCalibrated(const PullStats& s, const std::string& name) {
  ASSERT_GE(s.pulls.size(), kReplicas * 9 / 10u) << name << ": too many replicas not determined";
  EXPECT_GT(s.Std(), 0.7) << name;
  EXPECT_LT(s.Std(), 1.4) << name;
  EXPECT_LT(std::abs(s.Mean()), 0.3) << name;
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
      const auto g = SynthesizeBinary(truth, o, rng).front();
      const auto fit = FitDivergence("g", 0.5, 0, g.points, {});
      if (!fit.determined) continue;
      phic.Add(fit.phic.value, truth.phic(0.5), fit.phic.err);
      m.Add(fit.m.value, truth.m(0.5), fit.m.err);
      log_k.Add(fit.log_k.value, std::log(truth.k(0.5)), fit.log_k.err);
    }
    const std::string tag = with_errors ? " (eta_err)" : " (no eta_err)";
    ExpectCalibrated(phic, "phic" + tag);
    ExpectCalibrated(m, "m" + tag);
    ExpectCalibrated(log_k, "log_k" + tag);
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
      const auto g = SynthesizeBinary(truth, o, rng).front();
      const auto fit = FitDivergence("g", 0.5, 0, g.points, d);
      if (!fit.determined) continue;
      EXPECT_EQ(fit.phi_errors_used, use_phi_errors);
      phic.Add(fit.phic.value, truth.phic(0.5), fit.phic.err);
      m.Add(fit.m.value, truth.m(0.5), fit.m.err);
      m_unscaled.Add(fit.m.value, truth.m(0.5), fit.m.err / fit.solver.error_scale);
      log_k.Add(fit.log_k.value, std::log(truth.k(0.5)), fit.log_k.err);
    }
    std::printf("phi errors %s: pull std phic %.2f m %.2f (before the Birge ratio %.2f) log_k %.2f\n",
                use_phi_errors ? "used" : "ignored", phic.Std(), m.Std(), m_unscaled.Std(), log_k.Std());
    if (use_phi_errors) {
      ExpectCalibrated(phic, "phic (effective variance)");
      ExpectCalibrated(m, "m (effective variance)");
      ExpectCalibrated(log_k, "log_k (effective variance)");
    } else {
      // The eta errors alone understate m's error; the Birge ratio sees the
      // excess scatter and recovers part of it, not all (chi^2 of 12 points is noisy).
      EXPECT_GT(m_unscaled.Std(), 1.4) << "ignoring phi errors should understate the error of m";
      EXPECT_LT(m.Std(), m_unscaled.Std());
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
    const auto fit = FitBinary(SynthesizeBinary(truth, options, rng), {});
    const std::pair<const char*, const CombinationSet*> sets[] = {{"joint", fit.joint.determined ? &fit.joint.laws : nullptr},
                                                                  {"two_stage", fit.two_stage.determined() ? &fit.two_stage : nullptr}};
    for (const auto& [method, set] : sets) {
      if (set == nullptr) continue;
      const std::string p = std::string(method) + ".";
      for (const auto& [name, law, t] : {std::tuple{"phic", &set->phic, truth.phic}, std::tuple{"k", &set->k, truth.k},
                                         std::tuple{"m", &set->m, truth.m}}) {
        pulls[p + name + "_f"].Add(law->frictional.value, t.frictional, law->frictional.err);
        pulls[p + name + "_nf"].Add(law->frictionless.value, t.frictionless, law->frictionless.err);
        pulls[p + "b_" + name].Add(law->b.value, t.b, law->b.err);
      }
    }
  }
  ASSERT_EQ(pulls.size(), 18u);
  for (const auto& [name, stats] : pulls) {
    SCOPED_TRACE(name);
    RecordProperty(name + "_pull_std", std::to_string(stats.Std()));
    ExpectCalibrated(stats, name);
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
    const auto chi = FitChi(SynthesizeClm(truth, o, rng));
    if (chi.method == "joint")
      for (int i = 0; i < 6; ++i) pulls["chi." + chi.joint.names[i]].Add(chi.joint.params[i].value, chi_truth[i], chi.joint.params[i].err);
    const auto phi = FitPhi(SynthesizeClm(truth, precise_chi, rng), phi_options);
    if (phi.determined) {
      pulls["phi.kprime_f"].Add(phi.kprime_f.value, truth.kprime.frictional, phi.kprime_f.err);
      pulls["phi.kprime_nf"].Add(phi.kprime_nf.value, truth.kprime.frictionless, phi.kprime_nf.err);
      pulls["phi.b_kprime"].Add(phi.b_kprime.value, truth.kprime.b, phi.b_kprime.err);
    }
  }
  ASSERT_EQ(pulls.size(), 9u);
  for (const auto& [name, stats] : pulls) {
    SCOPED_TRACE(name);
    RecordProperty(name + "_pull_std", std::to_string(stats.Std()));
    RecordProperty(name + "_pull_mean", std::to_string(stats.Mean()));
    ExpectCalibrated(stats, name);
  }
}

// Stated errors three times smaller than the scatter (as when a run's blocking
// error misses fluctuations slower than the run): the unscaled pulls would
// have std ~3; the Birge ratio (CovarianceScale) restores calibration and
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
    auto g = SynthesizeBinary(truth, o, rng).front();
    for (auto& p : g.points) p.eta_err /= kUnderstatement;
    const auto fit = FitDivergence("g", 0.5, 0, g.points, {});
    if (!fit.determined) continue;
    ++fits;
    error_scale_sum += fit.solver.error_scale;
    phic.Add(fit.phic.value, truth.phic(0.5), fit.phic.err);
    m.Add(fit.m.value, truth.m(0.5), fit.m.err);
    log_k.Add(fit.log_k.value, std::log(truth.k(0.5)), fit.log_k.err);
  }
  ExpectCalibrated(phic, "phic (understated eta_err)");
  ExpectCalibrated(m, "m (understated eta_err)");
  ExpectCalibrated(log_k, "log_k (understated eta_err)");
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
    const auto fit = FitCombination("phic", points, Loss::kNone, 1.0);
    if (fit.determined) combination_b.Add(fit.b.value, law.b, fit.b.err);
  }
  ExpectCalibrated(combination_b, "combination b (understated errors)");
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
  const CurveSpec curves[] = {{PredictionProtocol::kConstFclPd, 0.3}, {PredictionProtocol::kConstFclPd, 3.0}};
  int inside = 0, checked = 0;
  double actual2 = 0, band2 = 0;
  for (int r = 0; r < 60; ++r) {
    const auto binary = FitBinary(SynthesizeBinary(truth.binary, {}, rng), binary_options);
    const auto laws = PredictionLawsOf(binary);
    const auto chi = FitChi(SynthesizeClm(truth, chi_options, rng));
    if (!laws.complete() || laws.phic->form != ChiLawForm::kCombination || chi.method == "none") continue;
    ASSERT_EQ(binary.method, GetParam() ? "joint" : "two_stage");
    ASSERT_EQ(laws.covariance.size(), 81u);
    PhiFitOptions po;
    po.fixed_phic = laws.phic->combination;
    const auto phi = FitPhi(SynthesizeClm(truth, phi_options, rng), po);
    if (!phi.determined) continue;
    PredictionModel model{*laws.phic, *laws.k,           *laws.m,   laws.phic->combination,
                          phi.kprime_law, truth.phi_exponent, chi.model, chi.model_covariance, laws.covariance, true};
    const auto draws = DrawModels(model, 200, 1000 + r, nullptr);
    for (const auto& spec : curves) {
      auto curve = PredictCurve(model, spec, J);
      AddBands(curve, draws);
      const auto reference = PredictCurve(exact, spec, J);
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
