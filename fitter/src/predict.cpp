#include "dst/fitter/predict.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace dst::fitter {
namespace {

double number_at(const nlohmann::json& root, const std::string& dotted, const std::string& path) {
  const nlohmann::json* node = &root;
  std::size_t start = 0;
  while (true) {
    const auto dot = dotted.find('.', start);
    const std::string key = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node->is_object() || !node->contains(key))
      throw std::invalid_argument(fmt::format("{}: key '{}': missing", path, dotted));
    node = &(*node)[key];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (node->is_object() && node->contains("value")) node = &(*node)["value"];
  if (!node->is_number())
    throw std::invalid_argument(fmt::format("{}: key '{}': not determined (not a number)", path, dotted));
  return node->get<double>();
}

CombinationLaw law_at(const nlohmann::json& j, const std::string& prefix, const std::string& name,
                      const std::string& path) {
  return {number_at(j, prefix + name + "_f", path), number_at(j, prefix + name + "_nf", path),
          number_at(j, prefix + "b_" + name, path)};
}

}  // namespace

PredictionModel load_prediction_model(const nlohmann::json& fit, const std::string& path) {
  if (fit.value("schema", "") != "dst.fit")
    throw std::invalid_argument(fmt::format("{}: key 'schema': expected \"dst.fit\"", path));
  PredictionModel m;
  if (fit.contains("laws")) {
    auto laws = eta_laws_from_json(fit["laws"], path);
    m.phic = std::move(laws.phic);
    m.k = std::move(laws.k);
    m.m = std::move(laws.m);
  } else {
    m.phic = law_at(fit, "", "phic", path);
    m.k = law_at(fit, "", "k", path);
    m.m = law_at(fit, "", "m", path);
  }
  if (fit.contains("phi_model") && fit["phi_model"].contains("kprime_law"))
    m.kprime = chi_law_from_json(fit["phi_model"]["kprime_law"], path, "phi_model.kprime_law");
  else
    m.kprime = law_at(fit, "phi_model.", "kprime", path);
  m.phi_phic = law_at(fit, "phi_model.", "phic", path);
  m.phi_exponent = number_at(fit, "phi_model.exponent", path);
  m.chi = {number_at(fit, "chi_f_model.model.ln_x1", path), number_at(fit, "chi_f_model.model.p1", path),
           number_at(fit, "chi_f_model.model.a2", path),    number_at(fit, "chi_f_model.model.c2", path),
           number_at(fit, "chi_f_model.model.a3", path),    number_at(fit, "chi_f_model.model.c3", path)};
  return m;
}

Protocol parse_protocol(const std::string& name) {
  if (name == "const_fcl_pd") return Protocol::const_fcl_pd;
  if (name == "const_fcl_gd") return Protocol::const_fcl_gd;
  if (name == "d_family") return Protocol::d_family;
  throw std::invalid_argument(fmt::format("--protocol: '{}' is not one of const_fcl_pd, const_fcl_gd, d_family", name));
}
std::string protocol_name(Protocol p) {
  switch (p) {
    case Protocol::const_fcl_pd: return "const_fcl_pd";
    case Protocol::const_fcl_gd: return "const_fcl_gd";
    case Protocol::d_family: return "d_family";
  }
  return "";
}
std::string protocol_parameter_name(Protocol p) {
  switch (p) {
    case Protocol::const_fcl_pd: return "fcl_pd";
    case Protocol::const_fcl_gd: return "fcl_gd";
    case Protocol::d_family: return "alpha";
  }
  return "";
}

double fcl_pd(const CurveSpec& spec, double J) {
  switch (spec.protocol) {
    case Protocol::const_fcl_pd: return spec.parameter;
    case Protocol::const_fcl_gd: return spec.parameter * J;  // f_cl/(gamma-dot eta0 d) * J
    case Protocol::d_family:
      if (spec.D == 0 || std::isinf(spec.D)) return spec.D;  // the two limits, whatever alpha
      return spec.D * std::pow(J / spec.J0, -spec.parameter);  // Eq. D solved for x
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> log_spaced(double lo, double hi, int n) {
  if (!(lo > 0) || !(hi > lo) || n < 2)
    throw std::invalid_argument(fmt::format("J grid: need 0 < J-min < J-max and points >= 2 (got {}, {}, {})", lo, hi, n));
  std::vector<double> J(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) J[i] = std::exp(std::log(lo) + (std::log(hi) - std::log(lo)) * i / (n - 1));
  return J;
}

StatePoint model_state(const PredictionModel& model, double x, double J) {
  const double chi = model.chi(x, J);
  return {chi, model.phi_phic(chi) + model.kprime(chi) * std::pow(J, model.phi_exponent)};
}

namespace {

// Contiguous runs of flagged segments -> ranges.
class RangeCollector {
 public:
  void add(bool flagged, const CurvePoint& q, const CurvePoint& p) {
    if (flagged) {
      if (!open_) current_ = {q.J, p.J, std::min(q.phi, p.phi), std::max(q.phi, p.phi),
                              std::min(q.pressure, p.pressure), std::max(q.pressure, p.pressure)};
      current_.J_hi = p.J;
      current_.phi_lo = std::min(current_.phi_lo, p.phi);
      current_.phi_hi = std::max(current_.phi_hi, p.phi);
      current_.pressure_lo = std::min(current_.pressure_lo, p.pressure);
      current_.pressure_hi = std::max(current_.pressure_hi, p.pressure);
      open_ = true;
    } else {
      close();
    }
  }
  void close() {
    if (open_) ranges.push_back(current_);
    open_ = false;
  }
  std::vector<Range> ranges;

 private:
  bool open_ = false;
  Range current_{};
};

}  // namespace

Curve predict_curve(const PredictionModel& model, const CurveSpec& spec, const std::vector<double>& J) {
  Curve curve;
  curve.spec = spec;
  for (double j : J) {
    CurvePoint p;
    p.J = j;
    p.fcl = fcl_pd(spec, j);
    p.pressure = 1.0 / p.fcl;
    const auto state = model_state(model, p.fcl, j);
    p.chi_f = state.chi_f;
    p.phi = state.phi;
    const double gap = model.phic(p.chi_f) - p.phi;
    p.valid = gap > 0 && std::isfinite(p.phi);
    p.eta = p.valid ? model.k(p.chi_f) * std::pow(gap, -model.m(p.chi_f)) : std::numeric_limits<double>::quiet_NaN();
    if (!p.valid) ++curve.invalid_points;
    // Fixed gamma-dot: log J and log x both fall by d log P (central difference).
    const double h = 1e-4;
    const double up = model_state(model, p.fcl * std::exp(-h), j * std::exp(-h)).phi;
    const double down = model_state(model, p.fcl * std::exp(h), j * std::exp(h)).phi;
    p.dphi_dlogP = (up - down) / (2 * h);
    p.negative_compressibility = p.dphi_dlogP < 0 ? 1 : 0;
    curve.points.push_back(p);
  }
  const double x0 = curve.points.front().fcl;
  bool varies = false;
  for (const auto& p : curve.points) varies = varies || p.fcl != x0;
  curve.along_curve_applicable = varies && x0 > 0 && std::isfinite(x0);

  RangeCollector fixed_rate, along;
  int branch = 0, last_deta_dphi_sign = 0, last_dphi_sign = 0, last_deta_sign = 0;
  for (std::size_t i = 0; i < curve.points.size(); ++i) {
    auto& p = curve.points[i];
    p.phi_falls_as_P_rises = curve.along_curve_applicable ? 0 : -1;
    if (i == 0) continue;
    const auto& q = curve.points[i - 1];
    fixed_rate.add(p.negative_compressibility == 1 && q.negative_compressibility == 1, q, p);
    if (!p.valid || !q.valid) {
      p.branch = branch;
      continue;
    }
    // Segment q -> p along increasing J.
    const double dphi = p.phi - q.phi, deta = p.eta - q.eta;
    const int sphi = (dphi > 0) - (dphi < 0), seta = (deta > 0) - (deta < 0), s = sphi * seta;
    if (last_dphi_sign != 0 && sphi != 0 && sphi != last_dphi_sign) curve.cusps.push_back({q.J, q.phi, q.eta, "phi_turning"});
    if (last_deta_sign != 0 && seta != 0 && seta != last_deta_sign) curve.cusps.push_back({q.J, q.phi, q.eta, "eta_turning"});
    if (last_deta_dphi_sign != 0 && s != 0 && s != last_deta_dphi_sign) ++branch;
    if (sphi != 0) last_dphi_sign = sphi;
    if (seta != 0) last_deta_sign = seta;
    if (s != 0) last_deta_dphi_sign = s;
    p.branch = branch;
    if (curve.along_curve_applicable) {
      const double dlogP = std::log(p.pressure) - std::log(q.pressure);
      p.phi_falls_as_P_rises = dlogP != 0 && dphi / dlogP < 0 ? 1 : 0;
      along.add(p.phi_falls_as_P_rises == 1, q, p);
    }
  }
  fixed_rate.close();
  along.close();
  curve.negative_compressibility = fixed_rate.ranges;
  curve.phi_falls_as_P_rises = along.ranges;
  return curve;
}

std::string curves_csv(const std::vector<Curve>& curves) {
  if (curves.empty()) return {};
  std::string out = fmt::format(
      "{},J,fcl,chi_f,phi,eta,pressure,branch,dphi_dlogP,negative_compressibility,phi_falls_as_P_rises,valid\n",
                                protocol_parameter_name(curves.front().spec.protocol));
  for (const auto& c : curves)
    for (const auto& p : c.points)
      out += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{:.17g},{},{},{}\n",
                         c.spec.parameter, p.J, p.fcl, p.chi_f, p.phi, p.eta, p.pressure, p.branch, p.dphi_dlogP,
                         p.negative_compressibility, p.phi_falls_as_P_rises, p.valid ? 1 : 0);
  return out;
}

static nlohmann::json finite_or_string(double x) {
  if (std::isfinite(x)) return x;
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return nullptr;
}

nlohmann::json curves_json(const std::vector<Curve>& curves) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : curves) {
    nlohmann::json j;
    j["protocol"] = protocol_name(c.spec.protocol);
    j[protocol_parameter_name(c.spec.protocol)] = c.spec.parameter;
    if (c.spec.protocol == Protocol::d_family) {
      j["D"] = finite_or_string(c.spec.D);
      j["J0"] = c.spec.J0;
    }
    j["points"] = c.points.size();
    j["invalid_points"] = c.invalid_points;
    if (c.invalid_points > 0) j["invalid_reason"] = "phi >= phic(chi_f): outside the divergence law; eta is NaN there";
    j["non_monotonic"] = !c.cusps.empty();
    j["multi_valued_eta"] = false;
    j["cusps"] = nlohmann::json::array();
    for (const auto& k : c.cusps) {
      j["cusps"].push_back({{"J", k.J}, {"phi", k.phi}, {"eta", k.eta}, {"kind", k.kind}});
      if (k.kind == "phi_turning") j["multi_valued_eta"] = true;
    }
    const auto ranges = [](const std::vector<Range>& rs) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& r : rs)
        out.push_back({{"J", {r.J_lo, r.J_hi}},
                       {"phi", {r.phi_lo, r.phi_hi}},
                       {"pressure", {finite_or_string(r.pressure_lo), finite_or_string(r.pressure_hi)}}});
      return out;
    };
    j["negative_compressibility"] = ranges(c.negative_compressibility);
    if (c.along_curve_applicable)
      j["phi_falls_as_P_rises"] = ranges(c.phi_falls_as_P_rises);
    else
      j["phi_falls_as_P_rises"] = "not_applicable: f_cl/(P d) is constant along this curve, so P is";
    list.push_back(j);
  }
  return {{"schema", "dst.curves"},
          {"schema_version", 1},
          {"columns",
           {{"J", "viscous number gamma-dot eta0 / P"},
            {"fcl", "f_cl/(P d) at this point"},
            {"chi_f", "fraction of frictional contacts"},
            {"phi", "packing fraction"},
            {"eta", "viscosity eta/eta0 (NaN where invalid)"},
            {"pressure", "P d / f_cl = 1/fcl (pressure at fixed f_cl)"},
            {"branch", "index of the monotonic branch of eta(phi); increments where d eta/d phi changes sign"},
            {"dphi_dlogP", "d phi/d log P at fixed gamma-dot and f_cl (the paper's dynamic compressibility times phi)"},
            {"negative_compressibility", "1 where dphi_dlogP < 0"},
            {"phi_falls_as_P_rises", "1 where phi falls while P = f_cl/(d fcl) rises along the curve (segment ending here), 0 otherwise, -1 not applicable"},
            {"valid", "1 if phi < phic(chi_f)"}}},
          {"curves", list}};
}

}  // namespace dst::fitter
