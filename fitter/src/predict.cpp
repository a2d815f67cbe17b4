#include "dst/fitter/predict.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <optional>
#include <random>
#include <limits>
#include <stdexcept>
#include <utility>

namespace dst::fitter {
namespace {

double NumberAt(const nlohmann::json& root, const std::string& dotted, const std::string& path) {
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

CombinationLaw LawAt(const nlohmann::json& j, const std::string& prefix, const std::string& name,
                      const std::string& path) {
  return {NumberAt(j, prefix + name + "_f", path), NumberAt(j, prefix + name + "_nf", path),
          NumberAt(j, prefix + "b_" + name, path)};
}

}  // namespace

PredictionModel LoadPredictionModel(const nlohmann::json& fit, const std::string& path) {
  if (fit.value("schema", "") != "dst.fit")
    throw std::invalid_argument(fmt::format("{}: key 'schema': expected \"dst.fit\"", path));
  PredictionModel m;
  if (fit.contains("laws")) {
    auto laws = EtaLawsFromJson(fit["laws"], path);
    m.phic = std::move(laws.phic);
    m.k = std::move(laws.k);
    m.m = std::move(laws.m);
  } else {
    m.phic = LawAt(fit, "", "phic", path);
    m.k = LawAt(fit, "", "k", path);
    m.m = LawAt(fit, "", "m", path);
  }
  if (fit.contains("phi_model") && fit["phi_model"].contains("kprime_law"))
    m.kprime = ChiLawFromJson(fit["phi_model"]["kprime_law"], path, "phi_model.kprime_law");
  else
    m.kprime = LawAt(fit, "phi_model.", "kprime", path);
  m.phi_phic = LawAt(fit, "phi_model.", "phic", path);
  m.phi_exponent = NumberAt(fit, "phi_model.exponent", path);
  m.chi = {NumberAt(fit, "chi_f_model.model.ln_x1", path), NumberAt(fit, "chi_f_model.model.p1", path),
           NumberAt(fit, "chi_f_model.model.a2", path),    NumberAt(fit, "chi_f_model.model.c2", path),
           NumberAt(fit, "chi_f_model.model.a3", path),    NumberAt(fit, "chi_f_model.model.c3", path)};
  if (fit.contains("laws") && fit["laws"].contains("covariance") && !fit["laws"]["covariance"].is_null()) {
    const std::size_t n = LawParameters(m.phic).size() + LawParameters(m.k).size() + LawParameters(m.m).size();
    m.eta_laws_covariance = ReadCovariance(fit["laws"], n, fmt::format("{}: key 'laws", path));
  }
  if (fit["chi_f_model"].contains("model_covariance")) {
    nlohmann::json holder{{"covariance", fit["chi_f_model"]["model_covariance"]}};
    m.chi_covariance = ReadCovariance(holder, 6, fmt::format("{}: key 'chi_f_model.model_", path));
  }
  // `dst fit clm --binary` copies the binary phic law into phi_model: the same
  // numbers mean the same law, so a draw moves both.
  m.phi_phic_is_phic = fit["phi_model"].value("phic_source", "") == "binary" &&
                       m.phic.form == ChiLawForm::kCombination && m.phic.combination.frictional == m.phi_phic.frictional &&
                       m.phic.combination.frictionless == m.phi_phic.frictionless && m.phic.combination.b == m.phi_phic.b;
  return m;
}

namespace {

// x = mean + L z with L L^T = covariance (eigen-decomposition; negative
// eigenvalues from rounding are clipped to zero).
class NormalDraw {
 public:
  NormalDraw(const std::vector<double>& mean, const std::vector<double>& covariance) : mean_(mean) {
    const int n = static_cast<int>(mean.size());
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> c(covariance.data(), n, n);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(c);
    root_ = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  }
  std::vector<double> operator()(std::mt19937_64& rng) const {
    std::normal_distribution<double> normal;
    Eigen::VectorXd z(static_cast<Eigen::Index>(mean_.size()));
    for (Eigen::Index i = 0; i < z.size(); ++i) z(i) = normal(rng);
    const Eigen::VectorXd x = root_ * z;
    std::vector<double> out(mean_);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] += x(static_cast<Eigen::Index>(i));
    return out;
  }

 private:
  std::vector<double> mean_;
  Eigen::MatrixXd root_;
};

// Laws drawn together from one covariance of their numbers in turn:
// combination laws in (y_f, y_nf, ln b), interpolated ones in their knot values.
class LawsDraw {
 public:
  LawsDraw(std::vector<ChiLaw PredictionModel::*> slots, const PredictionModel& model,
           const std::vector<double>& covariance)
      : slots_(std::move(slots)), model_(model), draw_(Mean(), LogBCovariance(covariance)) {}
  void operator()(PredictionModel& into, std::mt19937_64& rng) const {
    const auto values = draw_(rng);
    std::size_t at = 0;
    for (const auto slot : slots_) {
      ChiLaw law = model_.*slot;
      std::vector<double> v(values.begin() + at, values.begin() + at + LawParameters(law).size());
      at += v.size();
      if (law.form == ChiLawForm::kCombination) v[2] = std::exp(v[2]);
      SetLawParameters(law, v);
      into.*slot = std::move(law);
    }
  }

 private:
  std::vector<double> Mean() const {
    std::vector<double> out;
    for (const auto slot : slots_) {
      auto v = LawParameters(model_.*slot);
      if ((model_.*slot).form == ChiLawForm::kCombination) v[2] = std::log(v[2]);
      out.insert(out.end(), v.begin(), v.end());
    }
    return out;
  }
  // From b to ln b: d ln b / d b = 1/b on the b entries.
  std::vector<double> LogBCovariance(std::vector<double> c) const {
    std::vector<double> jac;
    for (const auto slot : slots_) {
      const ChiLaw& law = model_.*slot;
      const auto n = LawParameters(law).size();
      for (std::size_t i = 0; i < n; ++i)
        jac.push_back(law.form == ChiLawForm::kCombination && i == 2 ? 1.0 / law.combination.b : 1.0);
    }
    const std::size_t n = jac.size();
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) c[a * n + b] *= jac[a] * jac[b];
    return c;
  }
  std::vector<ChiLaw PredictionModel::*> slots_;
  const PredictionModel& model_;
  NormalDraw draw_;
};

}  // namespace

std::vector<PredictionModel> DrawModels(const PredictionModel& model, int samples, std::uint64_t seed,
                                         PredictionUncertainty* report) {
  PredictionUncertainty local;
  PredictionUncertainty& r = report != nullptr ? *report : local;
  r = {};
  r.samples = samples;
  r.seed = seed;
  struct Slot {
    const char* name;
    ChiLaw PredictionModel::*law;
  };
  const Slot slots[] = {{"laws.phic", &PredictionModel::phic},
                        {"laws.k", &PredictionModel::k},
                        {"laws.m", &PredictionModel::m},
                        {"phi_model.kprime", &PredictionModel::kprime}};
  std::vector<LawsDraw> laws;
  bool phic_drawn = false;
  std::size_t first = 0;
  if (!model.eta_laws_covariance.empty()) {
    laws.emplace_back(std::vector{&PredictionModel::phic, &PredictionModel::k, &PredictionModel::m}, model,
                      model.eta_laws_covariance);
    r.drawn.push_back("laws.phic, laws.k, laws.m (together, laws.covariance)");
    phic_drawn = true;
    first = 3;
  }
  for (std::size_t i = first; i < std::size(slots); ++i) {
    const auto& s = slots[i];
    const ChiLaw& law = model.*s.law;
    const auto n = LawParameters(law).size();
    if (!law.covariance.empty() && law.covariance.size() == n * n) {
      laws.emplace_back(std::vector{s.law}, model, law.covariance);
      r.drawn.push_back(s.name);
      phic_drawn = phic_drawn || s.law == &PredictionModel::phic;
    } else {
      r.fixed.push_back(fmt::format("{}: no covariance in FIT.json (made by an older dst? refit)", s.name));
    }
  }
  std::optional<NormalDraw> chi;
  const auto& c = model.chi;
  if (model.chi_covariance.size() == 36) {
    chi.emplace(std::vector<double>{c.ln_x1, c.p1, c.a2, c.c2, c.a3, c.c3}, model.chi_covariance);
    r.drawn.push_back("chi_f_model");
  } else {
    r.fixed.push_back("chi_f_model: no model_covariance in FIT.json (made by an older dst? refit)");
  }
  if (model.phi_phic_is_phic && phic_drawn)
    r.drawn.push_back("phi_model.phic (the binary phic law, drawn with it)");
  else
    r.fixed.push_back("phi_model.phic: not the binary phic law with a covariance; held at its value");

  // Nothing to draw (a FIT.json without covariances): no band, rather than a
  // band of zero width that would claim an exact prediction.
  if (laws.empty() && !chi) {
    r.samples = 0;
    return {};
  }
  std::mt19937_64 rng(seed);
  std::vector<PredictionModel> out;
  out.reserve(static_cast<std::size_t>(std::max(samples, 0)));
  for (int i = 0; i < samples; ++i) {
    PredictionModel d = model;
    for (const auto& draw : laws) draw(d, rng);
    if (chi) {
      const auto p = (*chi)(rng);
      d.chi = {p[0], p[1], p[2], p[3], p[4], p[5]};
    }
    if (model.phi_phic_is_phic && phic_drawn) d.phi_phic = d.phic.combination;
    out.push_back(std::move(d));
  }
  return out;
}

Protocol FamilyProtocol(PredictionProtocol p) {
  for (const auto& [prediction, family] : kPredictionProtocols)
    if (prediction == p) return family;
  assert(false && "kPredictionProtocols has a row per PredictionProtocol");
  return Protocol::kGrid;
}
PredictionProtocol ParseProtocol(const std::string& name) {
  const std::optional<Protocol> family = ProtocolFromKeyword(name);
  std::string known;
  for (const auto& [prediction, f] : kPredictionProtocols) {
    if (family == f) return prediction;
    known += (known.empty() ? "" : ", ") + ProtocolName(prediction);
  }
  throw std::invalid_argument(fmt::format("--protocol: '{}' is not one of {}", name, known));
}
std::string ProtocolName(PredictionProtocol p) { return KeywordOf(FamilyProtocol(p)); }
std::string ProtocolParameterName(PredictionProtocol p) {
  switch (p) {
    case PredictionProtocol::kConstFclPd: return "fcl_pd";
    case PredictionProtocol::kConstFclGd: return "fcl_gd";
    case PredictionProtocol::kDFamily: return "alpha";
  }
  return "";
}

double FclPd(const CurveSpec& spec, double J) {
  switch (spec.protocol) {
    case PredictionProtocol::kConstFclPd: return spec.parameter;
    case PredictionProtocol::kConstFclGd: return spec.parameter * J;  // f_cl/(gamma-dot eta0 d) * J
    case PredictionProtocol::kDFamily:
      if (spec.D == 0 || std::isinf(spec.D)) return spec.D;  // the two limits, whatever alpha
      return spec.D * std::pow(J / spec.J0, -spec.parameter);  // Eq. D solved for x
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::vector<double> LogSpaced(double lo, double hi, int n) {
  if (!(lo > 0) || !(hi > lo) || n < 2)
    throw std::invalid_argument(fmt::format("J grid: need 0 < J-min < J-max and points >= 2 (got {}, {}, {})", lo, hi, n));
  std::vector<double> J(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) J[i] = std::exp(std::log(lo) + (std::log(hi) - std::log(lo)) * i / (n - 1));
  return J;
}

StatePoint ModelState(const PredictionModel& model, double x, double J) {
  const double chi = model.chi(x, J);
  return {chi, model.phi_phic(chi) + model.kprime(chi) * std::pow(J, model.phi_exponent)};
}

namespace {

// Contiguous runs of flagged segments -> ranges.
class RangeCollector {
 public:
  void Add(bool flagged, const CurvePoint& q, const CurvePoint& p) {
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
      Close();
    }
  }
  void Close() {
    if (open_) ranges.push_back(current_);
    open_ = false;
  }
  std::vector<Range> ranges;

 private:
  bool open_ = false;
  Range current_{};
};

}  // namespace

Curve PredictCurve(const PredictionModel& model, const CurveSpec& spec, const std::vector<double>& J) {
  Curve curve;
  curve.spec = spec;
  for (double j : J) {
    CurvePoint p;
    p.J = j;
    p.fcl = FclPd(spec, j);
    p.pressure = 1.0 / p.fcl;
    const auto state = ModelState(model, p.fcl, j);
    p.chi_f = state.chi_f;
    p.phi = state.phi;
    const double gap = model.phic(p.chi_f) - p.phi;
    p.valid = gap > 0 && std::isfinite(p.phi);
    p.eta = p.valid ? model.k(p.chi_f) * std::pow(gap, -model.m(p.chi_f)) : std::numeric_limits<double>::quiet_NaN();
    if (!p.valid) ++curve.invalid_points;
    // Fixed gamma-dot: log J and log x both fall by d log P (central difference).
    const double h = 1e-4;
    const double up = ModelState(model, p.fcl * std::exp(-h), j * std::exp(-h)).phi;
    const double down = ModelState(model, p.fcl * std::exp(h), j * std::exp(h)).phi;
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
    fixed_rate.Add(p.negative_compressibility == 1 && q.negative_compressibility == 1, q, p);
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
      along.Add(p.phi_falls_as_P_rises == 1, q, p);
    }
  }
  fixed_rate.Close();
  along.Close();
  curve.negative_compressibility = fixed_rate.ranges;
  curve.phi_falls_as_P_rises = along.ranges;
  return curve;
}

namespace {
// The q-quantile (0 < q < 1) of values, linear between order statistics.
double Quantile(std::vector<double>& values, double q) {
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  if (std::isinf(values[hi]) || std::isinf(values[lo])) return values[hi];
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}
constexpr double kLowQuantile = 0.15865525393145707;  // Phi(-1)
}  // namespace

void AddBands(Curve& curve, const std::vector<PredictionModel>& draws) {
  if (draws.empty()) return;
  std::vector<double> chi(draws.size()), phi(draws.size()), ln_eta(draws.size());
  for (auto& p : curve.points) {
    for (std::size_t i = 0; i < draws.size(); ++i) {
      const auto& d = draws[i];
      const auto state = ModelState(d, p.fcl, p.J);
      chi[i] = state.chi_f;
      phi[i] = state.phi;
      const double gap = d.phic(state.chi_f) - state.phi;
      // A draw jammed here (phi >= phic) has an infinite viscosity, not none.
      ln_eta[i] = gap > 0 ? std::log(d.k(state.chi_f)) - d.m(state.chi_f) * std::log(gap)
                          : std::numeric_limits<double>::infinity();
      if (!std::isfinite(state.phi)) ln_eta[i] = std::numeric_limits<double>::infinity();
    }
    p.chi_f_lo = Quantile(chi, kLowQuantile);
    p.chi_f_hi = Quantile(chi, 1 - kLowQuantile);
    p.phi_lo = Quantile(phi, kLowQuantile);
    p.phi_hi = Quantile(phi, 1 - kLowQuantile);
    const double lo = Quantile(ln_eta, kLowQuantile), hi = Quantile(ln_eta, 1 - kLowQuantile);
    p.eta_lo = std::exp(lo);
    p.eta_hi = std::exp(hi);
    p.ln_eta_err = (hi - lo) / 2;
  }
}

std::string CurvesCsv(const std::vector<Curve>& curves) {
  if (curves.empty()) return {};
  std::string out = fmt::format(
      "{},J,fcl,chi_f,phi,eta,pressure,branch,dphi_dlogP,negative_compressibility,phi_falls_as_P_rises,valid,"
      "chi_f_lo,chi_f_hi,phi_lo,phi_hi,eta_lo,eta_hi,ln_eta_err\n",
      ProtocolParameterName(curves.front().spec.protocol));
  for (const auto& c : curves)
    for (const auto& p : c.points)
      out += fmt::format(
          "{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{:.17g},{},{},{},"
          "{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n",
          c.spec.parameter, p.J, p.fcl, p.chi_f, p.phi, p.eta, p.pressure, p.branch, p.dphi_dlogP,
          p.negative_compressibility, p.phi_falls_as_P_rises, p.valid ? 1 : 0, p.chi_f_lo, p.chi_f_hi, p.phi_lo,
          p.phi_hi, p.eta_lo, p.eta_hi, p.ln_eta_err);
  return out;
}

static nlohmann::json FiniteOrString(double x) {
  if (std::isfinite(x)) return x;
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return nullptr;
}

nlohmann::json CurvesJson(const std::vector<Curve>& curves, const PredictionUncertainty& uncertainty) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : curves) {
    nlohmann::json j;
    j["protocol"] = ProtocolName(c.spec.protocol);
    j[ProtocolParameterName(c.spec.protocol)] = c.spec.parameter;
    if (c.spec.protocol == PredictionProtocol::kDFamily) {
      j["D"] = FiniteOrString(c.spec.D);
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
                       {"pressure", {FiniteOrString(r.pressure_lo), FiniteOrString(r.pressure_hi)}}});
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
            {"valid", "1 if phi < phic(chi_f)"},
            {"chi_f_lo", "15.87 percentile of chi_f over the drawn models (see uncertainty); chi_f_hi the 84.13"},
            {"phi_lo", "15.87 percentile of phi over the drawn models; phi_hi the 84.13"},
            {"eta_lo", "15.87 percentile of eta over the drawn models, a jammed draw counting as inf; eta_hi the 84.13"},
            {"ln_eta_err", "(ln eta_hi - ln eta_lo) / 2: one sigma of ln eta (inf when eta_hi is)"}}},
          {"uncertainty",
           {{"method", "parametric bootstrap: models drawn from the FIT.json covariances (Birge-scaled): phic, k "
                       "and m together (laws.covariance), k' and chi_f each on its own; combination exponents drawn "
                       "in ln b"},
            {"samples", uncertainty.samples},
            {"seed", uncertainty.seed},
            {"drawn", uncertainty.drawn},
            {"fixed", uncertainty.fixed},
            {"ignored", "correlations of the binary laws with k' and chi_f (fitted to another table), and the "
                        "error of each binary group's mean chi_f"}}},
          {"curves", list}};
}

}  // namespace dst::fitter
