// phi(chi_f, J) = phic(chi_f) + k'(chi_f) J^e, paper Eq. (phi) with e = 0.45,
// phic and k' both of the combination form (Eq. phic).
#include <Eigen/Dense>
#include <fmt/format.h>

#include <cmath>

#include "dst/fitter/clm_fit.hpp"
#include "dst/fitter/least_squares.hpp"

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
    const T g_kprime = combination_weight(s.chi, T(exp(p[2])));
    const T g_phic = combination_weight(s.chi, T(exp(p[5])));
    const T kprime = p[0] * g_kprime + p[1] * (T(1.0) - g_kprime);
    const T phic = p[3] * g_phic + p[4] * (T(1.0) - g_phic);
    return phic + kprime * exp(p[6] * std::log(s.J));
  }
};

// For fixed exponents the model is linear in (k'_f, k'_nf[, phic_f, phic_nf]):
// scan the exponents and solve the linear problem to seed the fit.
std::array<double, kParams> seed_phi(const std::vector<ChiJ>& s, const std::vector<double>& phi,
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
          const double g = combination_weight(s[i].chi, b_kp), je = std::pow(s[i].J, e);
          A(i, 0) = g * je;
          A(i, 1) = (1 - g) * je;
          y(i) = phi[i];
          if (o.fixed_phic) {
            y(i) -= (*o.fixed_phic)(s[i].chi);
          } else {
            const double h = combination_weight(s[i].chi, b_pc);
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

}  // namespace

PhiFit fit_phi(const std::vector<ClmRow>& rows, const PhiFitOptions& options) {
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
  const auto fit = least_squares<kParams>(PhiModel{}, samples, phi, err, seed_phi(samples, phi, options), constant);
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
  return out;
}

nlohmann::json to_json(const PhiFit& f) {
  nlohmann::json j;
  j["form"] = "phi = phic(chi_f) + kprime(chi_f) J^exponent, kprime(chi) = kprime_f chi^b_kprime + kprime_nf (1 - chi^b_kprime)";
  j["determined"] = f.determined;
  j["phic_source"] = f.phic_source;
  j["exponent_fitted"] = f.exponent_fitted;
  if (f.determined) {
    j["kprime_f"] = to_json(f.kprime_f);
    j["kprime_nf"] = to_json(f.kprime_nf);
    j["b_kprime"] = to_json(f.b_kprime);
    j["exponent"] = to_json(f.exponent);
    j["phic_f"] = to_json(f.phic_f);
    j["phic_nf"] = to_json(f.phic_nf);
    j["b_phic"] = to_json(f.b_phic);
  } else {
    j["reason"] = f.reason;
    if (!f.exponent_fitted) j["exponent"] = to_json(f.exponent);
  }
  j["solver"] = to_json(f.solver);
  return j;
}

}  // namespace dst::fitter
