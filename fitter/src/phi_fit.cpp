// phi(chi_f, J) = phic(chi_f) + k'(chi_f) J^e, paper Eq. (phi) with e = 0.45,
// phic and k' both of the combination form (Eq. phic). Fallback when that k'
// form degenerates (our CLM data want k' about -0.8 for most chi_f and -0.45
// only as chi_f -> 0, so b_k' runs to 0 and k'_nf to infinity): k' piecewise
// linear in chi_f, which at fixed phic and e is a linear least-squares problem.
#include <Eigen/Dense>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "dst/fitter/clm_fit.hpp"
#include "least_squares.hpp"

namespace dst::fitter {
namespace {

// p = (k'_f, k'_nf, ln b_k', phic_f, phic_nf, ln b_phic, e).
constexpr int kParams = 7;
struct ChiJ {
  double chi, J;
};
struct PhiModel {
  template <typename T>
  T operator()(const T* p, const ChiJ& s) const {
    using std::exp;
    const T g_kprime = CombinationWeight(s.chi, T(exp(p[2])));
    const T g_phic = CombinationWeight(s.chi, T(exp(p[5])));
    const T kprime = p[0] * g_kprime + p[1] * (T(1.0) - g_kprime);
    const T phic = p[3] * g_phic + p[4] * (T(1.0) - g_phic);
    return phic + kprime * exp(p[6] * std::log(s.J));
  }
};

// For fixed exponents the model is linear in (k'_f, k'_nf[, phic_f, phic_nf]):
// scan the exponents and solve the linear problem to seed the fit.
std::array<double, kParams> SeedPhi(const std::vector<ChiJ>& s, const std::vector<double>& phi,
                                     const PhiFitOptions& o) {
  std::array<double, kParams> best{-0.5, -0.5, 0.0, 0.8, 0.8, 0.0, o.exponent};
  if (o.fixed_phic) best = {-0.5, -0.5, 0.0, o.fixed_phic->frictional, o.fixed_phic->frictionless,
                            std::log(o.fixed_phic->b), o.exponent};
  double best_rss = INFINITY;
  const std::vector<double> bs{0.25, 0.5, 1.0, 2.0, 4.0};
  const std::vector<double> es = o.fit_exponent ? std::vector<double>{0.3, 0.45, 0.6, 0.8} : std::vector<double>{o.exponent};
  const std::vector<double> b_phics = o.fixed_phic ? std::vector<double>{o.fixed_phic->b} : bs;
  const int cols = o.fixed_phic ? 2 : 4;
  for (double e : es)
    for (double b_kp : bs)
      for (double b_pc : b_phics) {
        Eigen::MatrixXd A(s.size(), cols);
        Eigen::VectorXd y(s.size());
        for (std::size_t i = 0; i < s.size(); ++i) {
          const double g = CombinationWeight(s[i].chi, b_kp), je = std::pow(s[i].J, e);
          A(i, 0) = g * je;
          A(i, 1) = (1 - g) * je;
          y(i) = phi[i];
          if (o.fixed_phic) {
            y(i) -= (*o.fixed_phic)(s[i].chi);
          } else {
            const double h = CombinationWeight(s[i].chi, b_pc);
            A(i, 2) = h;
            A(i, 3) = 1 - h;
          }
        }
        const Eigen::VectorXd c = A.colPivHouseholderQr().solve(y);
        const double rss = (A * c - y).squaredNorm();
        if (!(rss < best_rss)) continue;
        best_rss = rss;
        best[0] = c(0); best[1] = c(1); best[2] = std::log(b_kp); best[6] = e;
        if (!o.fixed_phic) { best[3] = c(2); best[4] = c(3); best[5] = std::log(b_pc); }
      }
  return best;
}

// Weighted linear least squares for the knot values of k'(chi):
//   phi_i - phic(chi_i) = sum_j hat_j(chi_i) k'_j J_i^e,
// hat_j the piecewise-linear hat functions on kKprimeKnots. Errors scaled by
// sqrt(reduced chi2), as the other fits do, so a poor model widens them.
ChiLaw FitKprimePiecewise(const std::vector<ChiJ>& s, const std::vector<double>& phi,
                            const std::vector<double>& err, const CombinationLaw& phic, double e,
                            SolverReport& report, std::string& problem) {
  constexpr int kKnots = static_cast<int>(std::size(kKprimeKnots));
  const int n = static_cast<int>(s.size());
  bool weighted = true;
  for (double x : err) weighted = weighted && x > 0 && std::isfinite(x);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, kKnots);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    const double w = weighted ? 1.0 / err[i] : 1.0, je = std::pow(s[i].J, e);
    const double chi = std::clamp(s[i].chi, 0.0, 1.0);
    int j = 0;
    while (j + 2 < kKnots && chi > kKprimeKnots[j + 1]) ++j;
    const double t = (chi - kKprimeKnots[j]) / (kKprimeKnots[j + 1] - kKprimeKnots[j]);
    A(i, j) = (1 - t) * je * w;
    A(i, j + 1) = t * je * w;
    y(i) = (phi[i] - phic(s[i].chi)) * w;
  }
  report = {};
  report.points = n;
  report.parameters = kKnots;
  report.weighted = weighted;
  report.termination = "CONVERGENCE";
  report.message = "linear least squares (piecewise-linear k')";
  report.iterations = 1;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (n <= kKnots || qr.rank() < kKnots) {
    problem = fmt::format("piecewise k': {} rows do not constrain {} knots (rank {})", n, kKnots, qr.rank());
    return {};
  }
  const Eigen::VectorXd c = qr.solve(y);
  const double rss = (A * c - y).squaredNorm();
  report.final_cost = 0.5 * rss;
  report.reduced_chi2 = rss / (n - kKnots);
  const double scale = CovarianceScale(report);
  const Eigen::MatrixXd cov = (A.transpose() * A).inverse() * scale;
  std::vector<ChiLawKnot> knots;
  for (int j = 0; j < kKnots; ++j) knots.push_back({kKprimeKnots[j], c(j), std::sqrt(cov(j, j))});
  ChiLaw law = InterpolatedLaw(std::move(knots), "");
  law.source = "clm_piecewise_linear";
  law.covariance.assign(kKnots * kKnots, 0.0);
  for (int a = 0; a < kKnots; ++a)
    for (int b = 0; b < kKnots; ++b) law.covariance[a * kKnots + b] = cov(a, b);
  return law;
}

}  // namespace

PhiFit FitPhi(const std::vector<ClmRow>& rows, const PhiFitOptions& options) {
  PhiFit out;
  out.phic_source = options.fixed_phic ? "binary" : "clm";
  out.exponent_fitted = options.fit_exponent;
  std::vector<ChiJ> samples;
  std::vector<double> phi, err;
  for (const auto& r : rows) {
    samples.push_back({r.chi_f, r.J});
    phi.push_back(r.phi);
    err.push_back(r.phi_err);
  }
  std::vector<int> constant;
  if (options.fixed_phic) constant = {3, 4, 5};
  if (!options.fit_exponent) constant.push_back(6);
  const auto fit = LeastSquares<kParams>(PhiModel{}, samples, phi, err, SeedPhi(samples, phi, options), constant);
  out.solver = fit.solver;
  const double b_kp = std::exp(fit.p[2]), b_pc = std::exp(fit.p[5]);
  out.kprime_f = {fit.p[0], fit.err(0)};
  out.kprime_nf = {fit.p[1], fit.err(1)};
  out.b_kprime = {b_kp, b_kp * fit.err(2)};
  out.phic_f = {fit.p[3], options.fixed_phic ? kNaN : fit.err(3)};
  out.phic_nf = {fit.p[4], options.fixed_phic ? kNaN : fit.err(4)};
  out.b_phic = {b_pc, options.fixed_phic ? kNaN : b_pc * fit.err(5)};
  out.exponent = {fit.p[6], options.fit_exponent ? fit.err(6) : kNaN};
  out.reason = fit.problem();
  if (out.reason.empty() && !(out.b_kprime.err < 10 * b_kp))
    out.reason = fmt::format("exponent b_kprime = {:.3g} +- {:.3g} not determined (chi_f range too narrow?)", b_kp,
                             out.b_kprime.err);
  if (out.reason.empty() && !options.fixed_phic && !(out.b_phic.err < 10 * b_pc))
    out.reason = fmt::format("exponent b_phic = {:.3g} +- {:.3g} not determined; pass --binary", b_pc, out.b_phic.err);
  out.determined = out.reason.empty();
  if (out.determined) {
    out.kprime_law = ChiLaw(out.kprime(), "clm");
    // (k'_f, k'_nf, b) from (k'_f, k'_nf, ln b): d b / d ln b = b.
    const double jac[3] = {1.0, 1.0, b_kp};
    out.kprime_law.covariance.assign(9, 0.0);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) out.kprime_law.covariance[a * 3 + b] = jac[a] * fit.covariance[a * kParams + b] * jac[b];
  } else if (options.fixed_phic) {
    SolverReport linear;
    std::string problem;
    ChiLaw law = FitKprimePiecewise(samples, phi, err, *options.fixed_phic, options.exponent, linear, problem);
    if (problem.empty()) {
      law.reason = fmt::format("combination k' not determined: {}", out.reason);
      out.combination_reason = out.reason;
      out.kprime_law = std::move(law);
      out.solver = linear;
      out.exponent = {options.exponent, kNaN};
      out.exponent_fitted = false;
      out.reason.clear();
      out.determined = true;
    } else {
      out.reason += "; " + problem;
    }
  }
  return out;
}

nlohmann::json ToJson(const PhiFit& f) {
  nlohmann::json j;
  j["form"] = "phi = phic(chi_f) + kprime(chi_f) J^exponent, kprime(chi) = kprime_f chi^b_kprime + kprime_nf (1 - chi^b_kprime)";
  j["determined"] = f.determined;
  j["phic_source"] = f.phic_source;
  j["exponent_fitted"] = f.exponent_fitted;
  if (f.determined && f.kprime_law.form == ChiLawForm::kInterpolated) {
    j["kprime_law"] = ToJson(f.kprime_law);
    j["combination_reason"] = f.combination_reason;
    j["exponent"] = ToJson(f.exponent);
    j["phic_f"] = ToJson(f.phic_f);
    j["phic_nf"] = ToJson(f.phic_nf);
    j["b_phic"] = ToJson(f.b_phic);
  } else if (f.determined) {
    j["kprime_law"] = ToJson(f.kprime_law);
    j["kprime_f"] = ToJson(f.kprime_f);
    j["kprime_nf"] = ToJson(f.kprime_nf);
    j["b_kprime"] = ToJson(f.b_kprime);
    j["exponent"] = ToJson(f.exponent);
    j["phic_f"] = ToJson(f.phic_f);
    j["phic_nf"] = ToJson(f.phic_nf);
    j["b_phic"] = ToJson(f.b_phic);
  } else {
    j["reason"] = f.reason;
    if (!f.exponent_fitted) j["exponent"] = ToJson(f.exponent);
  }
  j["solver"] = ToJson(f.solver);
  return j;
}

}  // namespace dst::fitter
