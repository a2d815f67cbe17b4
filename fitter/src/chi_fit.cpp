// Fits of chi_f(f_cl/Pd, J): paper Eq. (chi_f) per group, then the smooth
// laws of chi_model.hpp, two-stage and joint.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "dst/fitter/clm_fit.hpp"
#include "least_squares.hpp"

namespace dst::fitter {
namespace {

// p = (k1, k2, ln k3); sample = J.
struct ChiShapeModel {
  template <typename T>
  T operator()(const T* p, const double& J) const {
    using std::exp;
    return ChiShapeAt(p[0], p[1], T(exp(p[2])), J);
  }
};
// k1(x) = 1 / (1 + exp(p1 (ln x - ln x1))), p = (ln x1, p1); sample = ln x.
struct K1Law {
  template <typename T>
  T operator()(const T* p, const double& lx) const {
    using std::exp;
    return T(1.0) / (T(1.0) + exp(p[1] * (T(lx) - p[0])));
  }
};
// a + c ln x, p = (a, c); sample = ln x. Used for k2 and ln k3.
struct LinearInLogX {
  template <typename T>
  T operator()(const T* p, const double& lx) const { return p[0] + p[1] * lx; }
};
struct XJ {
  double x, J;
};
struct JointChiModel {
  template <typename T>
  T operator()(const T* p, const XJ& s) const { return ChiModelAt(p, s.x, s.J); }
};

// Grid seed: for fixed (k2, J*), with k3 = J*^k2, chi is linear in k1.
std::array<double, 3> SeedShape(const std::vector<double>& J, const std::vector<double>& chi) {
  const double lo = std::log(*std::min_element(J.begin(), J.end())) - 3.0;
  const double hi = std::log(*std::max_element(J.begin(), J.end())) + 3.0;
  std::array<double, 3> best{0.5, 1.0, 0.0};
  double best_rss = INFINITY;
  for (double k2 : {-3.0, -2.0, -1.5, -1.0, -0.75, -0.5, -0.25, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0})
    for (int i = 0; i <= 30; ++i) {
      const double ln_k3 = k2 * (lo + (hi - lo) * i / 30.0);
      double num = 0, den = 0;
      std::vector<double> h(J.size());
      for (std::size_t j = 0; j < J.size(); ++j) {
        const double t = std::pow(J[j], k2);
        h[j] = t / (std::exp(ln_k3) + t);
        num += (chi[j] - h[j]) * (1 - h[j]);
        den += (1 - h[j]) * (1 - h[j]);
      }
      if (!(den > 0)) continue;
      const double k1 = num / den;
      double rss = 0;
      for (std::size_t j = 0; j < J.size(); ++j) {
        const double r = chi[j] - (k1 + (1 - k1) * h[j]);
        rss += r * r;
      }
      if (rss < best_rss) { best_rss = rss; best = {k1, k2, ln_k3}; }
    }
  return best;
}

template <int N>
NamedFit Named(const SmallFit<N>& fit, std::string form, std::vector<std::string> names) {
  NamedFit out;
  out.form = std::move(form);
  out.names = std::move(names);
  out.solver = fit.solver;
  for (int i = 0; i < N; ++i) out.params.push_back({fit.p[i], fit.err(i)});
  if (fit.covariance_ok) out.covariance = fit.covariance;
  out.reason = fit.problem();
  out.determined = out.reason.empty();
  return out;
}

}  // namespace

ChiGroupFit FitChiGroup(const std::string& label, double fcl, const std::vector<ClmRow>& rows) {
  ChiGroupFit g;
  g.label = label;
  g.fcl = fcl;
  g.points = static_cast<int>(rows.size());
  std::vector<double> J, chi, err;
  for (const auto& r : rows) {
    J.push_back(r.J);
    chi.push_back(r.chi_f);
    err.push_back(r.chi_err);
  }
  if (g.points < 4) {
    g.reason = fmt::format("{} points, fewer than parameters+1 = 4", g.points);
    g.solver.points = g.points;
    g.solver.parameters = 3;
    return g;
  }
  const auto fit = LeastSquares<3>(ChiShapeModel{}, J, chi, err, SeedShape(J, chi));
  g.solver = fit.solver;
  g.reason = fit.problem();
  g.k1 = {fit.p[0], fit.err(0)};
  g.k2 = {fit.p[1], fit.err(1)};
  g.ln_k3 = {fit.p[2], fit.err(2)};
  g.k3 = {std::exp(fit.p[2]), std::exp(fit.p[2]) * fit.err(2)};
  g.determined = g.reason.empty() && std::isfinite(g.k1.err) && std::isfinite(g.k2.err) && std::isfinite(g.ln_k3.err);
  if (g.reason.empty() && !g.determined) g.reason = "non-finite standard errors";
  return g;
}

ChiFit FitChi(const std::vector<ClmRow>& rows) {
  ChiFit out;
  std::map<double, std::vector<ClmRow>> by_fcl;
  for (const auto& r : rows) by_fcl[r.fcl].push_back(r);
  std::vector<double> lx, k1, k1_err, k2, k2_err, lk3, lk3_err;
  for (const auto& [fcl, group] : by_fcl) {
    out.groups.push_back(FitChiGroup(fmt::format("{:g}", fcl), fcl, group));
    const auto& g = out.groups.back();
    if (!g.determined) continue;
    lx.push_back(std::log(fcl));
    k1.push_back(g.k1.value); k1_err.push_back(g.k1.err);
    k2.push_back(g.k2.value); k2_err.push_back(g.k2.err);
    lk3.push_back(g.ln_k3.value); lk3_err.push_back(g.ln_k3.err);
  }
  // Seed of the logistic: a straight line through logit(k1) against ln x.
  std::array<double, 2> k1_seed{0.0, 1.0};
  if (lx.size() >= 2) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (std::size_t i = 0; i < lx.size(); ++i) {
      const double c = std::clamp(k1[i], 0.02, 0.98), y = std::log((1 - c) / c);  // = p1 (lx - ln x1)
      sx += lx[i]; sy += y; sxx += lx[i] * lx[i]; sxy += lx[i] * y;
    }
    const double n = static_cast<double>(lx.size()), det = n * sxx - sx * sx;
    if (std::abs(det) > 0) {
      const double slope = (n * sxy - sx * sy) / det, intercept = (sy - slope * sx) / n;
      if (std::abs(slope) > 1e-6) k1_seed = {-intercept / slope, slope};
    }
  }
  out.k1_law = Named(LeastSquares<2>(K1Law{}, lx, k1, k1_err, k1_seed), "k1 = 1/(1 + (x/x1)^p1)", {"ln_x1", "p1"});
  out.k2_law = Named(LeastSquares<2>(LinearInLogX{}, lx, k2, k2_err, {0.0, 0.0}), "k2 = a2 + c2 ln x", {"a2", "c2"});
  out.k3_law = Named(LeastSquares<2>(LinearInLogX{}, lx, lk3, lk3_err, {0.0, 0.0}), "k3 = exp(a3 + c3 ln x)", {"a3", "c3"});
  const bool two_stage = out.k1_law.determined && out.k2_law.determined && out.k3_law.determined;
  ChiModel two_stage_model{out.k1_law.params[0].value, out.k1_law.params[1].value, out.k2_law.params[0].value,
                           out.k2_law.params[1].value, out.k3_law.params[0].value, out.k3_law.params[1].value};
  if (two_stage) {
    std::vector<XJ> samples;
    std::vector<double> chi, err;
    for (const auto& r : rows) {
      samples.push_back({r.fcl, r.J});
      chi.push_back(r.chi_f);
      err.push_back(r.chi_err);
    }
    const std::array<double, 6> seed{two_stage_model.ln_x1, two_stage_model.p1, two_stage_model.a2,
                                     two_stage_model.c2,    two_stage_model.a3, two_stage_model.c3};
    out.joint = Named(LeastSquares<6>(JointChiModel{}, samples, chi, err, seed),
                      "chi_f = k1 + (1-k1) J^k2/(k3 + J^k2), k1, k2, k3 as above",
                      {"ln_x1", "p1", "a2", "c2", "a3", "c3"});
  } else {
    out.joint.reason = "two-stage laws not determined: no seed for the joint fit";
  }
  if (out.joint.determined) {
    const auto& p = out.joint.params;
    out.model = {p[0].value, p[1].value, p[2].value, p[3].value, p[4].value, p[5].value};
    out.method = "joint";
    out.model_covariance = out.joint.covariance;
  } else if (two_stage) {
    out.model = two_stage_model;
    out.method = "two_stage";
    // The three laws are fitted separately: a block-diagonal covariance.
    out.model_covariance.assign(36, 0.0);
    int offset = 0;
    for (const NamedFit* law : {&out.k1_law, &out.k2_law, &out.k3_law}) {
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) out.model_covariance[(offset + a) * 6 + offset + b] = law->covariance[a * 2 + b];
      offset += 2;
    }
  } else {
    out.method = "none";
  }
  return out;
}

nlohmann::json ToJson(const ChiGroupFit& g) {
  nlohmann::json j{{"group", g.label}, {"fcl", g.fcl}, {"points", g.points}, {"determined", g.determined}};
  if (g.determined) {
    j["k1"] = ToJson(g.k1);
    j["k2"] = ToJson(g.k2);
    j["k3"] = ToJson(g.k3);
    j["ln_k3"] = ToJson(g.ln_k3);
  } else {
    j["reason"] = g.reason;
  }
  j["solver"] = ToJson(g.solver);
  return j;
}

nlohmann::json ToJson(const NamedFit& f) {
  nlohmann::json j{{"form", f.form}, {"determined", f.determined}};
  if (f.determined) {
    for (std::size_t i = 0; i < f.names.size(); ++i) j[f.names[i]] = ToJson(f.params[i]);
    if (!f.covariance.empty()) j["covariance"] = f.covariance;
  } else
    j["reason"] = f.reason;
  j["solver"] = ToJson(f.solver);
  return j;
}

nlohmann::json ToJson(const ChiFit& f) {
  nlohmann::json j;
  j["form"] = "chi_f = k1 + (1 - k1) J^k2 / (k3 + J^k2), x = f_cl/(P d)";
  j["method"] = f.method;
  j["determined"] = f.method != "none";
  if (f.method != "none") {
    j["model"] = {{"ln_x1", f.model.ln_x1}, {"p1", f.model.p1}, {"a2", f.model.a2},
                  {"c2", f.model.c2},       {"a3", f.model.a3}, {"c3", f.model.c3}};
    if (!f.model_covariance.empty()) {
      j["model_covariance"] = f.model_covariance;
      j["model_covariance_order"] = {"ln_x1", "p1", "a2", "c2", "a3", "c3"};
    }
  }
  j["two_stage"] = {{"k1", ToJson(f.k1_law)}, {"k2", ToJson(f.k2_law)}, {"k3", ToJson(f.k3_law)}};
  j["joint"] = ToJson(f.joint);
  j["groups"] = nlohmann::json::array();
  for (const auto& g : f.groups) j["groups"].push_back(ToJson(g));
  return j;
}

}  // namespace dst::fitter
