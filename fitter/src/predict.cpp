#include "dst/fitter/predict.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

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
  m.phic = law_at(fit, "", "phic", path);
  m.k = law_at(fit, "", "k", path);
  m.m = law_at(fit, "", "m", path);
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

Curve predict_curve(const PredictionModel& model, const CurveSpec& spec, const std::vector<double>& J) {
  Curve curve;
  curve.spec = spec;
  for (double j : J) {
    CurvePoint p;
    p.J = j;
    p.fcl = fcl_pd(spec, j);
    p.pressure = 1.0 / p.fcl;
    p.chi_f = model.chi(p.fcl, j);
    p.phi = model.phi_phic(p.chi_f) + model.kprime(p.chi_f) * std::pow(j, model.phi_exponent);
    const double gap = model.phic(p.chi_f) - p.phi;
    p.valid = gap > 0 && std::isfinite(p.phi);
    p.eta = p.valid ? model.k(p.chi_f) * std::pow(gap, -model.m(p.chi_f)) : std::numeric_limits<double>::quiet_NaN();
    if (!p.valid) ++curve.invalid_points;
    curve.points.push_back(p);
  }
  // P is constant along the curve when x is: no compressibility to speak of.
  const double x0 = curve.points.front().fcl;
  curve.compressibility_applicable = std::isfinite(std::log(x0)) && x0 > 0;
  bool varies = false;
  for (const auto& p : curve.points) varies = varies || p.fcl != x0;
  curve.compressibility_applicable = curve.compressibility_applicable && varies;

  // Walk along J: segment i joins points i-1 and i.
  int branch = 0, last_deta_dphi_sign = 0, last_dphi_sign = 0, last_deta_sign = 0;
  bool in_range = false;
  Range range{};
  for (std::size_t i = 0; i < curve.points.size(); ++i) {
    auto& p = curve.points[i];
    p.negative_compressibility = curve.compressibility_applicable ? 0 : -1;
    if (i == 0) continue;
    const auto& q = curve.points[i - 1];
    if (!p.valid || !q.valid) {
      p.branch = branch;
      continue;
    }
    const double dphi = p.phi - q.phi, deta = p.eta - q.eta;
    const int sphi = (dphi > 0) - (dphi < 0), seta = (deta > 0) - (deta < 0);
    const int s = sphi * seta;
    if (last_dphi_sign != 0 && sphi != 0 && sphi != last_dphi_sign)
      curve.cusps.push_back({q.J, q.phi, q.eta, "phi_turning"});
    if (last_deta_sign != 0 && seta != 0 && seta != last_deta_sign)
      curve.cusps.push_back({q.J, q.phi, q.eta, "eta_turning"});
    if (last_deta_dphi_sign != 0 && s != 0 && s != last_deta_dphi_sign) ++branch;
    if (sphi != 0) last_dphi_sign = sphi;
    if (seta != 0) last_deta_sign = seta;
    if (s != 0) last_deta_dphi_sign = s;
    p.branch = branch;
    if (curve.compressibility_applicable) {
      const double dlogP = std::log(p.pressure) - std::log(q.pressure);
      const bool negative = dlogP != 0 && dphi / dlogP < 0;
      p.negative_compressibility = negative ? 1 : 0;
      if (negative && !in_range) {
        range = {q.J, p.J, std::min(q.phi, p.phi), std::max(q.phi, p.phi), std::min(q.pressure, p.pressure),
                 std::max(q.pressure, p.pressure)};
        in_range = true;
      } else if (negative) {
        range.J_hi = p.J;
        range.phi_lo = std::min(range.phi_lo, p.phi);
        range.phi_hi = std::max(range.phi_hi, p.phi);
        range.pressure_lo = std::min(range.pressure_lo, p.pressure);
        range.pressure_hi = std::max(range.pressure_hi, p.pressure);
      }
      if (!negative && in_range) {
        curve.negative_compressibility.push_back(range);
        in_range = false;
      }
    }
  }
  if (in_range) curve.negative_compressibility.push_back(range);
  return curve;
}

std::string curves_csv(const std::vector<Curve>& curves) {
  if (curves.empty()) return {};
  std::string out = fmt::format("{},J,fcl,chi_f,phi,eta,pressure,branch,negative_compressibility,valid\n",
                                protocol_parameter_name(curves.front().spec.protocol));
  for (const auto& c : curves)
    for (const auto& p : c.points)
      out += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{},{}\n", c.spec.parameter, p.J,
                         p.fcl, p.chi_f, p.phi, p.eta, p.pressure, p.branch, p.negative_compressibility,
                         p.valid ? 1 : 0);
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
    if (!c.compressibility_applicable) {
      j["negative_compressibility"] = "not_applicable: f_cl/(P d) is constant along this curve, so P is";
    } else {
      j["negative_compressibility"] = nlohmann::json::array();
      for (const auto& r : c.negative_compressibility)
        j["negative_compressibility"].push_back({{"J", {r.J_lo, r.J_hi}},
                                                 {"phi", {r.phi_lo, r.phi_hi}},
                                                 {"pressure", {finite_or_string(r.pressure_lo), finite_or_string(r.pressure_hi)}}});
    }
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
            {"negative_compressibility", "1 where d phi/d log P < 0 on the segment ending here, 0 otherwise, -1 not applicable"},
            {"valid", "1 if phi < phic(chi_f)"}}},
          {"curves", list}};
}

}  // namespace dst::fitter
