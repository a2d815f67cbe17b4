#include "dst/fitter/combination.hpp"

#include <fmt/format.h>

#include <cmath>

namespace dst::fitter {
namespace {

constexpr int kParams = 3;  // y_f, y_nf, beta = log b

struct CombinationResidual {
  double chi, y, sigma;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    const T g = CombinationWeight(chi, T(exp(p[2])));
    residual[0] = (y - (p[0] * g + p[1] * (T(1.0) - g))) / sigma;
    return true;
  }
};

// For fixed b the law is linear in (y_f, y_nf): 2x2 weighted least squares gives
// them and the weighted chi^2; ok is false where the normal equations are singular.
struct FixedBSolution {
  double yf = 0, ynf = 0, chi2 = INFINITY;
  bool ok = false;
};
FixedBSolution SolveAtFixedB(const std::vector<CombinationPoint>& pts, const std::vector<double>& w, double b) {
  double a11 = 0, a12 = 0, a22 = 0, r1 = 0, r2 = 0;
  for (std::size_t j = 0; j < pts.size(); ++j) {
    const double g = CombinationWeight(pts[j].chi, b), h = 1 - g;
    a11 += w[j] * g * g; a12 += w[j] * g * h; a22 += w[j] * h * h;
    r1 += w[j] * g * pts[j].y; r2 += w[j] * h * pts[j].y;
  }
  const double det = a11 * a22 - a12 * a12;
  if (!(std::abs(det) > 1e-300)) return {};
  FixedBSolution out;
  out.yf = (r1 * a22 - r2 * a12) / det;
  out.ynf = (a11 * r2 - a12 * r1) / det;
  out.chi2 = 0;
  for (std::size_t j = 0; j < pts.size(); ++j) {
    const double g = CombinationWeight(pts[j].chi, b);
    const double r = pts[j].y - out.yf * g - out.ynf * (1 - g);
    out.chi2 += w[j] * r * r;
  }
  out.ok = true;
  return out;
}

// Scan b and solve at each to seed the nonlinear fit.
std::array<double, 3> ScanSeed(const std::vector<CombinationPoint>& pts,
                                const std::vector<double>& w) {
  std::array<double, 3> best{pts.front().y, pts.back().y, 0.0};
  double best_rss = INFINITY;
  for (int i = 0; i <= 80; ++i) {
    const double b = std::pow(10.0, -2.0 + 3.5 * i / 80.0);  // 0.01 .. ~30
    const FixedBSolution at = SolveAtFixedB(pts, w, b);
    if (!at.ok) continue;
    if (at.chi2 < best_rss) { best_rss = at.chi2; best = {at.yf, at.ynf, std::log(b)}; }
  }
  return best;
}

// Where the profile crosses `threshold` between b_in (below it) and b_out (above it):
// bisection in log b.
double ProfileCrossing(const std::vector<CombinationPoint>& pts, const std::vector<double>& w, double b_in,
                        double b_out, double threshold) {
  double lo = std::log(b_in), hi = std::log(b_out);
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (CombinationProfileChi2(pts, w, std::exp(mid)) <= threshold ? lo : hi) = mid;
  }
  return std::exp(0.5 * (lo + hi));
}

// The 95 % profile interval of b (CombinationFit::b_profile_low/high): walk out
// from the fitted b on a log grid of 1 % steps until the profile passes the
// threshold, then bisect; a side that never passes it before 1e-3 or 1e3 is NaN.
void SetProfileInterval(CombinationFit& fit, const std::vector<CombinationPoint>& pts, const std::vector<double>& w,
                          double scale) {
  constexpr double kChi2OneDof95 = 3.841459;
  constexpr double kStep = 1.01, kBMin = 1e-3, kBMax = 1e3;
  const double b_fit = fit.b.value;
  const double chi2_min = CombinationProfileChi2(pts, w, b_fit);
  const double threshold = chi2_min + kChi2OneDof95 * scale;
  auto walk = [&](double direction_step) {
    double inside = b_fit;
    for (double b = b_fit * direction_step; b >= kBMin && b <= kBMax; b *= direction_step) {
      if (CombinationProfileChi2(pts, w, b) > threshold) return ProfileCrossing(pts, w, inside, b, threshold);
      inside = b;
    }
    return kNaN;
  };
  fit.b_profile_low = walk(1.0 / kStep);
  fit.b_profile_high = walk(kStep);
  fit.b_profile_computed = true;
}

}  // namespace

double CombinationProfileChi2(const std::vector<CombinationPoint>& pts, const std::vector<double>& w, double b) {
  return SolveAtFixedB(pts, w, b).chi2;  // INFINITY where singular
}

double CombinationLaw::operator()(double chi) const {
  const double g = CombinationWeight(chi, b);
  return frictional * g + frictionless * (1 - g);
}

CombinationFit FitCombination(const std::string& quantity,
                               const std::vector<CombinationPoint>& points, Loss loss,
                               double loss_scale) {
  CombinationFit fit;
  fit.quantity = quantity;
  const int n = static_cast<int>(points.size());
  fit.solver.points = n;
  fit.solver.parameters = kParams;
  if (n < kParams + 1) {
    fit.reason = fmt::format("{} determined groups, fewer than parameters+1 = {}", n, kParams + 1);
    return fit;
  }
  bool weighted = true;
  for (const auto& p : points) weighted = weighted && p.err > 0 && std::isfinite(p.err);
  std::vector<double> w(points.size(), 1.0);
  if (weighted)
    for (std::size_t j = 0; j < points.size(); ++j) w[j] = 1 / (points[j].err * points[j].err);
  auto seed = ScanSeed(points, w);
  double sigma_unweighted = 1.0;
  if (!weighted) {
    double rss = 0;
    for (const auto& p : points) {
      const double r = p.y - CombinationLaw{seed[0], seed[1], std::exp(seed[2])}(p.chi);
      rss += r * r;
    }
    sigma_unweighted = std::max(std::sqrt(rss / (n - kParams)), 1e-12);
  }
  double p[kParams] = {seed[0], seed[1], seed[2]};
  ceres::Problem problem;
  for (const auto& pt : points) {
    auto* cost = new ceres::AutoDiffCostFunction<CombinationResidual, 1, kParams>(
        new CombinationResidual{pt.chi, pt.y, weighted ? pt.err : sigma_unweighted});
    problem.AddResidualBlock(cost, MakeLoss(loss, loss_scale), p);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(SmallProblemOptions(), &problem, &summary);
  fit.solver = MakeReport(summary, n, kParams, weighted);
  const double b = std::exp(p[2]);
  fit.frictional.value = p[0];
  fit.frictionless.value = p[1];
  fit.b.value = b;
  auto undetermined = [&](std::string why) {
    fit.determined = false;
    fit.reason = std::move(why);
    return fit;
  };
  if (!Converged(fit.solver))
    return undetermined(fmt::format("solver did not converge: {} ({})", fit.solver.termination,
                                    fit.solver.message));
  std::vector<double> cov;
  if (!BlockCovariance(problem, p, kParams, cov))
    return undetermined("covariance rank-deficient: chi values do not separate y_f, y_nf and b");
  const double scale = CovarianceScale(fit.solver);
  // (y_f, y_nf, beta) -> (y_f, y_nf, b): db/dbeta = b.
  const double jac[3] = {1, 1, b};
  fit.covariance.assign(9, 0.0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) fit.covariance[i * 3 + j] = jac[i] * cov[i * 3 + j] * jac[j] * scale;
  fit.frictional.err = std::sqrt(fit.covariance[0]);
  fit.frictionless.err = std::sqrt(fit.covariance[4]);
  fit.b.err = std::sqrt(fit.covariance[8]);
  if (!(fit.b.err < 10 * b) || b < 1e-3 || b > 1e3)
    return undetermined(fmt::format("exponent b = {:.3g} +- {:.3g} not determined", b, fit.b.err));
  fit.determined = true;
  if (loss == Loss::kNone) {
    // The chi^2 Ceres minimised: weights 1/err^2, or 1/sigma_unweighted^2.
    std::vector<double> chi2_weights(points.size(), 1.0 / (sigma_unweighted * sigma_unweighted));
    if (weighted) chi2_weights = w;
    SetProfileInterval(fit, points, chi2_weights, scale);
  }
  return fit;
}

CombinationFit FitCombinationWithSystematics(const std::string& quantity,
                                                const std::vector<CombinationPoint>& points) {
  CombinationFit fit = FitCombination(quantity, points, Loss::kNone, 1.0);
  if (!fit.determined) return fit;
  double spread = -1;
  auto consider = [&](const CombinationFit& variant) {
    if (!variant.determined) return kNaN;
    spread = std::max(spread, std::abs(variant.b.value - fit.b.value));
    return variant.b.value;
  };
  std::vector<CombinationPoint> unweighted = points;
  for (auto& p : unweighted) p.err = kNaN;  // no errors: equal weights (FitCombination)
  fit.b_unweighted = consider(FitCombination(quantity, unweighted, Loss::kNone, 1.0));
  for (std::size_t drop = 0; drop < points.size(); ++drop) {
    std::vector<CombinationPoint> rest;
    for (std::size_t j = 0; j < points.size(); ++j)
      if (j != drop) rest.push_back(points[j]);
    fit.b_leave_one_out.push_back(consider(FitCombination(quantity, rest, Loss::kNone, 1.0)));
  }
  fit.b_systematic = spread >= 0 ? spread : kNaN;
  return fit;
}

nlohmann::json ToJson(const CombinationFit& fit) {
  nlohmann::json j;
  j["quantity"] = fit.quantity;
  j["determined"] = fit.determined;
  if (fit.determined) {
    j["frictional"] = ToJson(fit.frictional);
    j["frictionless"] = ToJson(fit.frictionless);
    j["b"] = ToJson(fit.b);
    j["covariance_f_nf_b"] = fit.covariance;
    if (fit.b_profile_computed) {
      auto bound = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
      j["b_profile_95"] = {{"low", bound(fit.b_profile_low)}, {"high", bound(fit.b_profile_high)},
                           {"rule", "chi2(b) - chi2_min <= 3.84 x covariance scale; null: unbounded within [1e-3, 1e3]"}};
    }
    if (!fit.b_leave_one_out.empty()) {
      auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
      nlohmann::json loo = nlohmann::json::array();
      for (double v : fit.b_leave_one_out) loo.push_back(number(v));
      j["b_systematics"] = {{"unweighted", number(fit.b_unweighted)},
                            {"leave_one_group_out", loo},
                            {"systematic", number(fit.b_systematic)},
                            {"rule", "largest |b_variant - b| over the determined variants (unweighted, "
                                     "each group left out); null: none determined"}};
    }
  } else {
    j["reason"] = fit.reason;
  }
  j["solver"] = ToJson(fit.solver);
  return j;
}

}  // namespace dst::fitter
