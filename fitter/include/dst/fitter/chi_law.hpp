// A coefficient as a function of the frictional-contact fraction, y(chi), in
// the form a prediction uses: either the paper's combination law (Eq. phic,
// y_f chi^b + y_nf (1 - chi^b)) or, where the data do not determine that law,
// the piecewise-linear interpolation of the per-group values of a binary fit.
//
// Why the fallback exists: with our binary series the per-group m is U-shaped
// in chi_f, which no chi^b law can follow, so the m law is rank-deficient.
// Interpolating the measured m still lets `dst predict` draw every protocol;
// FIT.json names the form and the reason, so no figure passes it off as Eq. phic.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dst/fitter/combination.hpp"

namespace dst::fitter {

enum class ChiLawForm { kCombination, kInterpolated };
std::string ChiLawFormName(ChiLawForm form);

struct ChiLawKnot {
  double chi = kNaN, y = kNaN, err = kNaN;
};

struct ChiLaw {
  ChiLawForm form = ChiLawForm::kCombination;
  CombinationLaw combination;    // form == combination
  std::vector<ChiLawKnot> knots; // form == interpolated: increasing chi, at least 2
  std::string source;            // "joint", "two_stage" or "groups"
  std::string reason;            // why the combination law was not used (interpolated only)
  // Covariance of the law's numbers, row-major, for the prediction bands of
  // `dst predict`: combination (frictional, frictionless, b), 3 x 3;
  // interpolated: the knot values, n x n. Empty when unknown (older FIT.json).
  std::vector<double> covariance;

  ChiLaw() = default;
  // A combination law as a ChiLaw (tests and synthetic models).
  ChiLaw(const CombinationLaw& law, std::string from = "") : combination(law), source(std::move(from)) {}  // NOLINT
  // Piecewise linear in chi between knots, constant beyond the end knots.
  double operator()(double chi) const;
};

// Knots sorted by chi; throws std::invalid_argument if fewer than two distinct chi.
ChiLaw InterpolatedLaw(std::vector<ChiLawKnot> knots, std::string reason);

// Number of the law's parameters (3, or the number of knots) and their values
// in covariance order; set_parameters is the inverse (a drawn law).
std::vector<double> LawParameters(const ChiLaw& law);
void SetLawParameters(ChiLaw& law, const std::vector<double>& values);

nlohmann::json ToJson(const ChiLaw& law);
// Reads what ToJson wrote. Throws std::invalid_argument naming the file and
// the key, e.g. "results/fits/clm.json: key 'laws.m.knots[2].chi': missing".
ChiLaw ChiLawFromJson(const nlohmann::json& j, const std::string& path, const std::string& key);

// j["covariance"] as an n x n row-major matrix (finite, symmetric, diagonal >= 0),
// or empty when absent or null. `where` is "FILE: key 'PREFIX" (the message
// closes the quote). Throws std::invalid_argument.
std::vector<double> ReadCovariance(const nlohmann::json& j, std::size_t n, const std::string& where);

// phic(chi), k(chi) and m(chi) of Eq. eta-chi from the `laws` section that
// `dst fit binary` writes and `dst fit clm` copies. Throws std::invalid_argument
// naming the file and key, e.g. "FIT.json: key 'laws.complete': false: m: ...".
struct EtaLaws {
  ChiLaw phic, k, m;
};
EtaLaws EtaLawsFromJson(const nlohmann::json& laws, const std::string& path);

}  // namespace dst::fitter
