// Joint binary fit: paper Eq. (eta-chi) with phic(chi), k(chi), m(chi) all of
// the combination form (Eq. phic), fitted to every group's raw points at once,
// seeded by the two-stage result.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "dst/fitter/binary_fit.hpp"

namespace dst::fitter {
namespace {

// Parameter block layout: three (y_f, y_nf, log b) triples.
constexpr int kParams = 9;
constexpr int kPhic = 0, kK = 3, kM = 6;

template <typename T>
T JointLaw(const T* p, int offset, double chi) {
  const T g = CombinationWeight(chi, T(exp(p[offset + 2])));
  return p[offset] * g + p[offset + 1] * (T(1.0) - g);
}

struct JointResidual {
  double chi, phi, log_eta, sigma;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    const T phic = JointLaw(p, kPhic, chi), k = JointLaw(p, kK, chi), m = JointLaw(p, kM, chi);
    // Outside the model's domain: tell Ceres the step is infeasible instead of
    // returning the NaN of log(negative).
    if (!(phic - phi > T(0.0)) || !(k > T(0.0))) return false;
    residual[0] = (log_eta - (log(k) - m * log(phic - phi))) / sigma;
    return true;
  }
};

CombinationFit Unpack(const char* name, const double* p, int offset, const std::vector<double>& cov,
                      double scale) {
  CombinationFit f;
  f.quantity = name;
  const double b = std::exp(p[offset + 2]);
  f.frictional.value = p[offset];
  f.frictionless.value = p[offset + 1];
  f.b.value = b;
  const double jac[3] = {1, 1, b};
  f.covariance.assign(9, 0.0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      f.covariance[i * 3 + j] = jac[i] * jac[j] * scale * cov[(offset + i) * kParams + offset + j];
  f.frictional.err = std::sqrt(f.covariance[0]);
  f.frictionless.err = std::sqrt(f.covariance[4]);
  f.b.err = std::sqrt(f.covariance[8]);
  f.determined = std::isfinite(f.b.err) && f.b.err < 10 * b && b > 1e-3 && b < 1e3;
  if (!f.determined) f.reason = fmt::format("exponent b = {:.3g} +- {:.3g} not determined", b, f.b.err);
  return f;
}

}  // namespace

JointFit FitJoint(const std::vector<GroupData>& groups, const std::vector<GroupFit>& group_fits,
                   const CombinationSet& seed, const BinaryFitOptions& options) {
  JointFit fit;
  double p[kParams] = {seed.phic.frictional.value, seed.phic.frictionless.value, std::log(seed.phic.b.value),
                       seed.k.frictional.value,    seed.k.frictionless.value,    std::log(seed.k.b.value),
                       seed.m.frictional.value,    seed.m.frictionless.value,    std::log(seed.m.b.value)};
  // The two-stage phic(chi) may dip below a group's largest phi within its
  // errors; lift both limits just enough to start inside the domain.
  double deficit = -INFINITY;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    double max_phi = 0;
    for (const auto& pt : groups[g].points) max_phi = std::max(max_phi, pt.phi);
    deficit = std::max(deficit, max_phi - JointLaw(p, kPhic, group_fits[g].chi));
  }
  if (deficit >= 0) {
    p[kPhic] += deficit + 1e-4;
    p[kPhic + 1] += deficit + 1e-4;
  }
  for (int offset : {kK}) {
    if (!(p[offset] > 0)) p[offset] = 1e-3;
    if (!(p[offset + 1] > 0)) p[offset + 1] = 1e-3;
  }

  bool weighted = true;
  double pooled_ss = 0;
  int pooled_dof = 0;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (const auto& pt : groups[g].points) weighted = weighted && pt.eta_err > 0 && std::isfinite(pt.eta_err);
    const auto& gf = group_fits[g];
    if (gf.determined) {
      pooled_ss += gf.residual_rms_log_eta * gf.residual_rms_log_eta * gf.points;
      pooled_dof += gf.points - 3;
    }
  }
  // Unweighted: one pooled error of log eta; the covariance is rescaled by the
  // final residual variance, so only the robust-loss scale depends on it.
  const double pooled_sigma = pooled_dof > 0 ? std::max(std::sqrt(pooled_ss / pooled_dof), 1e-12) : 1.0;

  ceres::Problem problem;
  int n = 0;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    for (const auto& pt : groups[g].points) {
      // With phi errors, the effective variance of the group's own fit (its m and
      // phic), held fixed during the joint solve.
      const auto& gf = group_fits[g];
      double sigma = weighted ? pt.eta_err / pt.eta : pooled_sigma;
      if (weighted && options.divergence.use_phi_errors && gf.determined)
        sigma = EffectiveSigmaLogEta(sigma, pt.phi_err, gf.m.value, gf.phic.value - pt.phi);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<JointResidual, 1, kParams>(
                                   new JointResidual{group_fits[g].chi, pt.phi, std::log(pt.eta), sigma}),
                               MakeLoss(options.loss, options.loss_scale), p);
      ++n;
    }
  }
  ceres::Solver::Summary summary;
  ceres::Solve(SmallProblemOptions(), &problem, &summary);
  fit.solver = MakeReport(summary, n, kParams, weighted);
  auto fail = [&](std::string why) {
    fit.determined = false;
    fit.reason = std::move(why);
    return fit;
  };
  if (n < kParams + 1) return fail(fmt::format("{} points, fewer than parameters+1 = {}", n, kParams + 1));
  if (!Converged(fit.solver))
    return fail(fmt::format("solver did not converge: {} ({})", fit.solver.termination, fit.solver.message));
  for (std::size_t g = 0; g < groups.size(); ++g) {
    double max_phi = 0;
    for (const auto& pt : groups[g].points) max_phi = std::max(max_phi, pt.phi);
    if (JointLaw(p, kPhic, group_fits[g].chi) - max_phi < options.divergence.min_gap)
      return fail(fmt::format("phic(chi) sits on the largest phi of group {}", groups[g].label));
  }
  std::vector<double> cov;
  if (!BlockCovariance(problem, p, kParams, cov))
    return fail("covariance rank-deficient: the groups do not separate the nine parameters");
  const double scale = CovarianceScale(fit.solver);
  fit.laws.phic = Unpack("phic", p, kPhic, cov, scale);
  fit.laws.k = Unpack("k", p, kK, cov, scale);
  fit.laws.m = Unpack("m", p, kM, cov, scale);
  // All nine in (y_f, y_nf, b): b = exp(beta) at offsets 2, 5, 8.
  fit.covariance.assign(kParams * kParams, 0.0);
  double jac[kParams];
  for (int i = 0; i < kParams; ++i) jac[i] = i % 3 == 2 ? std::exp(p[i]) : 1.0;
  for (int i = 0; i < kParams; ++i)
    for (int j = 0; j < kParams; ++j) fit.covariance[i * kParams + j] = jac[i] * jac[j] * scale * cov[i * kParams + j];
  for (auto* law_fit : {&fit.laws.phic, &fit.laws.k, &fit.laws.m}) law_fit->solver = fit.solver;
  if (!fit.laws.determined()) return fail("an exponent b is not determined");
  fit.determined = true;
  return fit;
}

}  // namespace dst::fitter
