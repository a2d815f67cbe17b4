#include "dst/fitter/chi_law.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

namespace dst::fitter {

std::string ChiLawFormName(ChiLawForm form) {
  return form == ChiLawForm::kCombination ? "combination" : "interpolated";
}

double ChiLaw::operator()(double chi) const {
  if (form == ChiLawForm::kCombination) return combination(chi);
  if (chi <= knots.front().chi) return knots.front().y;
  if (chi >= knots.back().chi) return knots.back().y;
  const auto upper = std::upper_bound(knots.begin(), knots.end(), chi,
                                      [](double c, const ChiLawKnot& k) { return c < k.chi; });
  const auto& hi = *upper;
  const auto& lo = *(upper - 1);
  const double t = (chi - lo.chi) / (hi.chi - lo.chi);
  return lo.y + t * (hi.y - lo.y);
}

ChiLaw InterpolatedLaw(std::vector<ChiLawKnot> knots, std::string reason) {
  std::sort(knots.begin(), knots.end(), [](const ChiLawKnot& a, const ChiLawKnot& b) { return a.chi < b.chi; });
  for (std::size_t i = 1; i < knots.size(); ++i)
    if (!(knots[i].chi > knots[i - 1].chi))
      throw std::invalid_argument(fmt::format("interpolated law: two groups at chi = {}", knots[i].chi));
  if (knots.size() < 2 || !std::isfinite(knots.front().chi) || !std::isfinite(knots.back().chi))
    throw std::invalid_argument("interpolated law: needs at least two determined groups");
  ChiLaw law;
  law.form = ChiLawForm::kInterpolated;
  law.knots = std::move(knots);
  law.source = "groups";
  law.reason = std::move(reason);
  return law;
}

std::vector<double> LawParameters(const ChiLaw& law) {
  if (law.form == ChiLawForm::kCombination)
    return {law.combination.frictional, law.combination.frictionless, law.combination.b};
  std::vector<double> values;
  for (const auto& k : law.knots) values.push_back(k.y);
  return values;
}

void SetLawParameters(ChiLaw& law, const std::vector<double>& values) {
  assert(values.size() == LawParameters(law).size());
  if (law.form == ChiLawForm::kCombination) {
    law.combination = {values[0], values[1], values[2]};
    return;
  }
  for (std::size_t i = 0; i < law.knots.size(); ++i) law.knots[i].y = values[i];
}

nlohmann::json ToJson(const ChiLaw& law) {
  nlohmann::json j{{"form", ChiLawFormName(law.form)}, {"source", law.source}};
  if (law.form == ChiLawForm::kCombination) {
    j["frictional"] = law.combination.frictional;
    j["frictionless"] = law.combination.frictionless;
    j["b"] = law.combination.b;
  } else {
    j["reason"] = law.reason;
    j["knots"] = nlohmann::json::array();
    for (const auto& k : law.knots)
      j["knots"].push_back({{"chi", k.chi}, {"value", k.y}, {"err", std::isfinite(k.err) ? nlohmann::json(k.err) : nlohmann::json()}});
  }
  if (!law.covariance.empty()) j["covariance"] = law.covariance;
  return j;
}

namespace {
// `where` is "FILE: key 'PREFIX" and every message closes the quote.
double RequiredNumber(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw std::invalid_argument(fmt::format("{}.{}': missing", where, key));
  if (!j[key].is_number()) throw std::invalid_argument(fmt::format("{}.{}': not a number", where, key));
  return j[key].get<double>();
}
}  // namespace

std::vector<double> ReadCovariance(const nlohmann::json& j, std::size_t n, const std::string& where) {
  if (!j.is_object() || !j.contains("covariance") || j["covariance"].is_null()) return {};
  const auto& c = j["covariance"];
  if (!c.is_array() || c.size() != n * n)
    throw std::invalid_argument(fmt::format("{}.covariance': expected a list of {} x {} = {} numbers", where, n, n, n * n));
  std::vector<double> cov;
  for (const auto& x : c) {
    if (!x.is_number()) throw std::invalid_argument(fmt::format("{}.covariance': not a list of numbers", where));
    cov.push_back(x.get<double>());
  }
  for (std::size_t a = 0; a < n; ++a) {
    if (!(cov[a * n + a] >= 0) || !std::isfinite(cov[a * n + a]))
      throw std::invalid_argument(fmt::format("{}.covariance': diagonal entry {} = {} must be finite and >= 0", where, a, cov[a * n + a]));
    for (std::size_t b = 0; b < a; ++b)
      if (std::abs(cov[a * n + b] - cov[b * n + a]) > 1e-9 * (std::abs(cov[a * n + b]) + std::abs(cov[b * n + a])) + 1e-300)
        throw std::invalid_argument(fmt::format("{}.covariance': not symmetric at ({}, {})", where, a, b));
  }
  return cov;
}

ChiLaw ChiLawFromJson(const nlohmann::json& j, const std::string& path, const std::string& key) {
  const std::string where = fmt::format("{}: key '{}", path, key);
  if (!j.is_object() || !j.contains("form") || !j["form"].is_string())
    throw std::invalid_argument(fmt::format("{}.form': missing (expected \"combination\" or \"interpolated\")", where));
  const std::string form = j["form"].get<std::string>();
  if (form == "combination") {
    ChiLaw law({RequiredNumber(j, "frictional", where), RequiredNumber(j, "frictionless", where), RequiredNumber(j, "b", where)},
               j.value("source", ""));
    if (!(law.combination.b > 0)) throw std::invalid_argument(fmt::format("{}.b': {} must be > 0", where, law.combination.b));
    law.covariance = ReadCovariance(j, 3, where);
    return law;
  }
  if (form != "interpolated")
    throw std::invalid_argument(fmt::format("{}.form': '{}' is not \"combination\" or \"interpolated\"", where, form));
  if (!j.contains("knots") || !j["knots"].is_array())
    throw std::invalid_argument(fmt::format("{}.knots': missing or not a list", where));
  std::vector<ChiLawKnot> knots;
  for (std::size_t i = 0; i < j["knots"].size(); ++i) {
    const auto& k = j["knots"][i];
    const std::string at = fmt::format("{}.knots[{}]", where, i);
    knots.push_back({RequiredNumber(k, "chi", at), RequiredNumber(k, "value", at),
                     k.contains("err") && k["err"].is_number() ? k["err"].get<double>() : kNaN});
  }
  const std::size_t n = knots.size();
  ChiLaw law;
  try {
    law = InterpolatedLaw(std::move(knots), j.value("reason", ""));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(fmt::format("{}': {}", where, e.what()));
  }
  law.source = j.value("source", law.source);
  law.covariance = ReadCovariance(j, n, where);
  return law;
}

EtaLaws EtaLawsFromJson(const nlohmann::json& laws, const std::string& path) {
  if (!laws.is_object()) throw std::invalid_argument(fmt::format("{}: key 'laws': not an object", path));
  if (!laws.value("complete", false))
    throw std::invalid_argument(fmt::format("{}: key 'laws.complete': false: {}", path, laws.value("reason", "")));
  return {ChiLawFromJson(laws["phic"], path, "laws.phic"), ChiLawFromJson(laws["k"], path, "laws.k"),
          ChiLawFromJson(laws["m"], path, "laws.m")};
}

}  // namespace dst::fitter
