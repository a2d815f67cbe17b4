#include "dst/fitter/divergence_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <memory>

namespace dst::fitter {
namespace {

constexpr int kParams = 3;  // log k, m, u

// Residual of one point, normalised by the error of log eta (paper Eq. eta-phi).
struct DivergenceResidual {
  double phi, log_eta, sigma_log_eta, max_phi;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    // p = (log k, m, u); phic = max_phi + exp(u) keeps the gap positive.
    const T gap = max_phi + exp(p[2]) - phi;
    residual[0] = (log_eta - (p[0] - p[1] * log(gap))) / sigma_log_eta;
    return true;
  }
};

// Seed: for a fixed phic the model is linear in (log k, m), so a scan over the
// gap phic - max(phi) with weighted linear least squares finds the basin the
// nonlinear fit should start in.
struct Seed {
  double log_k = 0, m = 2, u = std::log(0.01), rss = INFINITY;
};
Seed ScanSeed(const std::vector<double>& phi, const std::vector<double>& log_eta,
               const std::vector<double>& w, double max_phi) {
  Seed best;
  for (int i = 0; i <= 60; ++i) {
    const double gap = std::pow(10.0, -6.0 + 6.0 * i / 60.0);  // 1e-6 .. 1
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t j = 0; j < phi.size(); ++j) {
      const double x = -std::log(max_phi + gap - phi[j]);
      sw += w[j]; sx += w[j] * x; sy += w[j] * log_eta[j];
      sxx += w[j] * x * x; sxy += w[j] * x * log_eta[j];
    }
    const double det = sw * sxx - sx * sx;
    if (!(std::abs(det) > 0)) continue;
    const double m = (sw * sxy - sx * sy) / det;
    const double a = (sy - m * sx) / sw;
    double rss = 0;
    for (std::size_t j = 0; j < phi.size(); ++j) {
      const double r = log_eta[j] - a - m * (-std::log(max_phi + gap - phi[j]));
      rss += w[j] * r * r;
    }
    if (rss < best.rss) best = {a, m, std::log(gap), rss};
  }
  return best;
}

}  // namespace

double EffectiveSigmaLogEta(double sigma_log_eta, double phi_err, double m, double gap) {
  if (!(phi_err > 0) || !std::isfinite(phi_err) || !(gap > 0)) return sigma_log_eta;
  const double slope = m / gap;  // |d log eta / d phi| of Eq. eta-phi
  return std::sqrt(sigma_log_eta * sigma_log_eta + slope * slope * phi_err * phi_err);
}

double DivergenceLogEta(double phi, double phic, double log_k, double m) {
  return log_k - m * std::log(phic - phi);
}

namespace {

// The points in the fit's variables: phi, log eta and the error of log eta.
struct LogPoints {
  std::vector<double> phi, log_eta, sigma;
  bool weighted = true;  // every point has a positive, finite relative error of eta
};

LogPoints LogPointsOf(const std::vector<DivergencePoint>& points) {
  LogPoints d;
  for (const auto& p : points) {
    assert(p.eta > 0 && "the table reader rejects non-positive eta");
    d.phi.push_back(p.phi);
    d.log_eta.push_back(std::log(p.eta));
    // eta_err is an absolute error of eta; its relative error is the error of log eta.
    const double s = p.eta_err / p.eta;
    if (!(s > 0) || !std::isfinite(s)) d.weighted = false;
    d.sigma.push_back(s);
  }
  return d;
}

// Solves for p = (log k, m, u) from the seed in p; with phi errors, repeats with
// the effective variance of each point until the weights are those of the
// solution they produce (a fixed point). One problem per solve: its residuals hold
// the weights, and the last one (returned) gives the covariance.
//
// Why relaxed: the plain iteration (weights from the previous solution) can
// oscillate. Near phic a larger m weights the closest points less, which lowers m
// again; on the binary table's N_f = 0 group at J = 1e-5 each step undid 93 % of
// the last, and after the 8 solves then allowed the fit reported m = 1.913, not the
// fixed point 1.872, with every solve "converged" (five other groups needed 10-49
// plain solves). So the weights are evaluated at a point w that moves a fraction
// alpha of the way to each new solution p. For a map whose residual g = p - w
// shrinks by a ratio r per plain step, alpha = 1/(1 - r) is the exact step (a
// secant step on g = 0); r is estimated from the last two residuals of m, and
// alpha kept in [0.1, 1] (1: the plain iteration, where r is not oscillating).
// Measured on that table: 6-10 solves per group, against 5-49 plain and 16-17 at
// a fixed alpha = 1/2.
std::unique_ptr<ceres::Problem> SolveDivergence(const LogPoints& d, const std::vector<DivergencePoint>& points,
                                                 double max_phi, bool with_phi_errors,
                                                 const DivergenceOptions& options, double* p,
                                                 ceres::Solver::Summary* summary, int* solves,
                                                 bool* weights_settled) {
  std::unique_ptr<ceres::Problem> problem;
  std::vector<double> sigma_used = d.sigma;
  // (m, u) at which sigma_used is evaluated: set by the first (phi-exact) solve.
  double m_weights = kNaN, u_weights = kNaN;
  double alpha = 0.5, previous_residual_m = kNaN;
  *weights_settled = !with_phi_errors;
  for (int solve = 0; solve < (with_phi_errors ? options.max_weight_solves : 1); ++solve) {
    if (solve > 0) {
      const double gap_weights = std::exp(u_weights);
      for (std::size_t j = 0; j < d.phi.size(); ++j)
        sigma_used[j] = EffectiveSigmaLogEta(d.sigma[j], points[j].phi_err, m_weights, max_phi + gap_weights - d.phi[j]);
    }
    problem = std::make_unique<ceres::Problem>();
    for (std::size_t j = 0; j < d.phi.size(); ++j) {
      auto* cost = new ceres::AutoDiffCostFunction<DivergenceResidual, 1, kParams>(
          new DivergenceResidual{d.phi[j], d.log_eta[j], sigma_used[j], max_phi});
      problem->AddResidualBlock(cost, MakeLoss(options.loss, options.loss_scale), p);
    }
    ceres::Solve(SmallProblemOptions(), problem.get(), summary);
    *solves = solve + 1;
    if (!with_phi_errors) break;
    if (solve == 0) {
      m_weights = p[1];
      u_weights = p[2];
      continue;
    }
    // Settled: the solution is the point its weights were evaluated at.
    if (std::abs(p[1] - m_weights) <= kEffectiveVarianceTolerance * std::max(1.0, std::abs(p[1])) &&
        std::abs(p[2] - u_weights) <= kEffectiveVarianceTolerance * std::max(1.0, std::abs(p[2]))) {
      *weights_settled = true;
      break;
    }
    const double residual_m = p[1] - m_weights;
    if (std::isfinite(previous_residual_m) && previous_residual_m != 0.0) {
      // g_now = g_before (1 + alpha (r - 1)) for a linear map: solve for r - 1.
      const double r_minus_1 = (residual_m / previous_residual_m - 1.0) / alpha;
      alpha = r_minus_1 < 0.0 ? std::clamp(-1.0 / r_minus_1, 0.1, 1.0) : 1.0;
    }
    previous_residual_m = residual_m;
    m_weights += alpha * residual_m;
    u_weights += alpha * (p[2] - u_weights);
  }
  return problem;
}

// Fills the covariance of (phic, log k, m) and the standard errors from the last
// solve's problem; returns why they are not determined, or an empty string.
std::string SetStandardErrors(GroupFit& fit, ceres::Problem& problem, double* p, double gap,
                                const DivergenceOptions& options) {
  std::vector<double> cov;
  if (!BlockCovariance(problem, p, kParams, cov))
    return "covariance rank-deficient: phic, k and m are not separately determined";
  // Ceres assumes unit-variance residuals: scale by the residual variance
  // without data errors, by the Birge ratio with them (CovarianceScale).
  const double scale = CovarianceScale(fit.solver);
  for (double& c : cov) c *= scale;
  // Map (log k, m, u) -> (phic, log k, m): d phic / d u = exp(u) = gap.
  const double jac[3][3] = {{0, 0, gap}, {1, 0, 0}, {0, 1, 0}};
  fit.covariance.assign(9, 0.0);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) fit.covariance[a * 3 + b] += jac[a][i] * cov[i * 3 + j] * jac[b][j];
  fit.phic.err = std::sqrt(fit.covariance[0]);
  fit.log_k.err = std::sqrt(fit.covariance[4]);
  fit.m.err = std::sqrt(fit.covariance[8]);
  fit.k.err = fit.k.value * fit.log_k.err;
  if (!std::isfinite(fit.phic.err) || !std::isfinite(fit.m.err) || !std::isfinite(fit.k.err))
    return "non-finite standard errors";
  // Whether the data locate phic at all is a property of where the points sit
  // (how far the closest is from phic) and of their stated errors: the rule was
  // calibrated so (DivergenceOptions), so it takes the error before the Birge
  // ratio. A poor fit is not a badly placed design; its larger scatter shows in
  // the reported (scaled) errors instead. (Without data errors there is no stated
  // error: the residual variance is all there is, as before.)
  const double stated_gap_err = fit.solver.weighted ? fit.phic.err / fit.solver.error_scale : fit.phic.err;
  if (stated_gap_err > options.max_relative_gap_error * gap)
    return fmt::format("distance to divergence phic - max(phi) = {:.3g} +- {:.3g} not determined to {:.0f}%", gap,
                       stated_gap_err, 100 * options.max_relative_gap_error);
  return "";
}

// The point that fits worst at p, for the message of a group that cannot be
// fitted: an outlier such as eta = 1e308 or an eta_err of 1e-300 (whose residual
// overflows) stops the solver, and the user needs its row, not only its group.
// Residuals are in units of each point's error, or of log eta without errors.
std::string WorstPoint(const LogPoints& d, const std::vector<DivergencePoint>& points, double max_phi,
                        const double* p) {
  std::size_t worst = points.size();
  double worst_r = -1;
  for (std::size_t j = 0; j < points.size(); ++j) {
    double r = std::abs(d.log_eta[j] - DivergenceLogEta(d.phi[j], max_phi + std::exp(p[2]), p[0], p[1]));
    if (d.weighted) r /= d.sigma[j];
    if (!std::isfinite(r)) r = INFINITY;  // an overflowed residual is the worst
    if (r > worst_r) worst_r = r, worst = j;
  }
  if (worst == points.size()) return "";
  const DivergencePoint& w = points[worst];
  const std::string size = !std::isfinite(worst_r) ? "overflows"
                           : d.weighted               ? fmt::format("is {:.3g} times its error", worst_r)
                                                      : fmt::format("is {:.3g} in log eta", worst_r);
  return fmt::format("; worst point: {}phi = {:.6g}, eta = {:.6g}, eta_err = {:.3g}: its residual {}",
                     w.where.empty() ? "" : w.where + ": ", w.phi, w.eta, w.eta_err, size);
}

}  // namespace

GroupFit FitDivergence(const std::string& label, double chi, double chi_err,
                        const std::vector<DivergencePoint>& points,
                        const DivergenceOptions& options) {
  GroupFit fit;
  fit.label = label;
  fit.chi = chi;
  fit.chi_err = chi_err;
  fit.points = static_cast<int>(points.size());
  fit.solver.parameters = kParams;
  fit.solver.points = fit.points;
  if (fit.points < kParams + 1) {
    fit.reason = fmt::format("{} points, fewer than parameters+1 = {}", fit.points, kParams + 1);
    return fit;
  }
  LogPoints d = LogPointsOf(points);
  const std::vector<double>& phi = d.phi;
  const std::vector<double>& log_eta = d.log_eta;
  const bool weighted = d.weighted;
  fit.max_phi = *std::max_element(phi.begin(), phi.end());

  std::vector<double> w(phi.size(), 1.0);
  if (weighted)
    for (std::size_t j = 0; j < phi.size(); ++j) {
      w[j] = 1.0 / (d.sigma[j] * d.sigma[j]);
      // A relative error so small that its weight overflows (eta_err = 1e-300)
      // would make every residual of that point infinite: name it instead.
      if (!std::isfinite(w[j])) {
        fit.reason = fmt::format("the weight of a point overflows: {}phi = {:.6g}, eta = {:.6g}, eta_err = {:.3g} "
                                 "(relative error {:.3g}; give eta_err a physical size or leave it empty)",
                                 points[j].where.empty() ? "" : points[j].where + ": ", points[j].phi,
                                 points[j].eta, points[j].eta_err, d.sigma[j]);
        return fit;
      }
    }
  const Seed seed = ScanSeed(phi, log_eta, w, fit.max_phi);
  if (!weighted) {
    // Without data errors, normalise residuals by the seed's RMS so that the
    // robust-loss scale means "so many typical residuals"; the covariance is
    // rescaled by the final residual variance below, so this choice cancels.
    const double rms = std::sqrt(seed.rss / (fit.points - kParams));
    std::fill(d.sigma.begin(), d.sigma.end(), rms > 1e-12 ? rms : 1e-12);
  }

  bool with_phi_errors = weighted && options.use_phi_errors;
  bool any_phi_err = false;
  for (const auto& pt : points) any_phi_err = any_phi_err || (pt.phi_err > 0 && std::isfinite(pt.phi_err));
  with_phi_errors = with_phi_errors && any_phi_err;

  double p[kParams] = {seed.log_k, seed.m, seed.u};
  ceres::Solver::Summary summary;
  std::unique_ptr<ceres::Problem> problem =
      SolveDivergence(d, points, fit.max_phi, with_phi_errors, options, p, &summary, &fit.solves,
                      &fit.effective_variance_settled);
  fit.phi_errors_used = with_phi_errors;
  fit.solver = MakeReport(summary, fit.points, kParams, weighted);

  const double gap = std::exp(p[2]);
  const double phic = fit.max_phi + gap;
  fit.phic.value = phic;
  fit.log_k.value = p[0];
  fit.k.value = std::exp(p[0]);
  fit.m.value = p[1];
  double ss = 0;
  for (std::size_t j = 0; j < phi.size(); ++j) {
    const double r = log_eta[j] - DivergenceLogEta(phi[j], phic, p[0], p[1]);
    ss += r * r;
  }
  fit.residual_rms_log_eta = std::sqrt(ss / fit.points);

  auto undetermined = [&](std::string why) {
    fit.determined = false;
    fit.reason = std::move(why);
    fit.phic.err = fit.k.err = fit.m.err = fit.log_k.err = kNaN;
    return fit;
  };
  if (!Converged(fit.solver))
    return undetermined(fmt::format("solver did not converge: {} ({}){}", fit.solver.termination,
                                    fit.solver.message, WorstPoint(d, points, fit.max_phi, p)));
  if (!fit.effective_variance_settled)
    return undetermined(fmt::format(
        "the phi-error weights did not settle in {} solves (m {:.6g}; --ignore-phi-err fits without them)",
        fit.solves, p[1]));
  if (gap < options.min_gap)
    return undetermined(fmt::format("phic sits on its bound max(phi) = {:.6g} (gap {:.3g} < {:.3g})",
                                    fit.max_phi, gap, options.min_gap));
  if (phic > options.max_phic)
    return undetermined(fmt::format("phic = {:.6g} above {:.3g}: data too far from the divergence",
                                    phic, options.max_phic));
  if (std::string why = SetStandardErrors(fit, *problem, p, gap, options); !why.empty())
    return undetermined(std::move(why));
  fit.determined = true;
  fit.reason.clear();
  return fit;
}

nlohmann::json ToJson(const GroupFit& g) {
  nlohmann::json j;
  j["group"] = g.label;
  j["chi"] = ToJson(Estimate{g.chi, g.chi_err});
  j["points"] = g.points;
  j["max_phi"] = std::isfinite(g.max_phi) ? nlohmann::json(g.max_phi) : nlohmann::json(nullptr);
  j["determined"] = g.determined;
  if (g.determined) {
    j["phic"] = ToJson(g.phic);
    j["k"] = ToJson(g.k);
    j["log_k"] = ToJson(g.log_k);
    j["m"] = ToJson(g.m);
    j["covariance_phic_logk_m"] = g.covariance;
  } else {
    j["reason"] = g.reason;
  }
  j["residual_rms_log_eta"] = std::isfinite(g.residual_rms_log_eta) ? nlohmann::json(g.residual_rms_log_eta) : nlohmann::json(nullptr);
  j["solver"] = ToJson(g.solver);
  j["phi_errors"] = g.phi_errors_used ? "effective variance: sigma_eff^2 = sigma_log_eta^2 + (m/(phic-phi))^2 phi_err^2"
                                      : "not used";
  j["solves"] = g.solves;
  j["effective_variance_settled"] = g.effective_variance_settled;
  return j;
}

}  // namespace dst::fitter
