// CLM-series fit (paper, SI fits behind Fig. 2 and Eq. chi_f, Eq. phi):
//  1. per f_cl/Pd group: chi_f(J) = k1 + (1 - k1) J^k2 / (k3 + J^k2);
//  2. k1, k2, k3 as the smooth functions of x = f_cl/Pd in chi_model.hpp,
//     two-stage (group values weighted by their errors) and jointly over all rows;
//  3. phi(chi_f, J) = phic(chi_f) + k'(chi_f) J^e (Eq. phi, e = 0.45 by default),
//     k'(chi) of the combination form, phic(chi) from the binary fit if given.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dst/fitter/chi_law.hpp"
#include "dst/fitter/chi_model.hpp"
#include "dst/fitter/combination.hpp"
#include "dst/fitter/table.hpp"

namespace dst::fitter {

struct ClmRow {
  double fcl = kNaN;  // f_cl / (P d) of the run
  double J = kNaN, chi_f = kNaN, phi = kNaN, eta = kNaN;
  double chi_err = kNaN, phi_err = kNaN;
};

// Required columns fcl (name configurable), J, chi_f, phi, eta; optional
// chi_f_err, phi_err. Throws TableError naming file:line:col.
std::vector<ClmRow> ReadClmRows(const Table& table, const std::string& fcl_column, const RowPolicy& policy = {});

struct ChiGroupFit {
  std::string label;
  double fcl = kNaN;
  int points = 0;
  Estimate k1, k2, k3, ln_k3;
  bool determined = false;
  std::string reason;
  SolverReport solver;
};

// A fitted law with named parameters, for k1(x), k2(x), k3(x) and the joint fit.
struct NamedFit {
  std::string form;
  std::vector<std::string> names;
  std::vector<Estimate> params;
  std::vector<double> covariance;  // of params, row-major (scaled); empty if unknown
  bool determined = false;
  std::string reason;
  SolverReport solver;
};

struct ChiFit {
  std::vector<ChiGroupFit> groups;
  NamedFit k1_law, k2_law, k3_law;  // two-stage
  NamedFit joint;                   // six parameters over all rows
  std::string method;               // "joint", "two_stage" or "none"
  ChiModel model;                   // the chosen method's parameters
  // Covariance of model (ln_x1, p1, a2, c2, a3, c3), 6 x 6 row-major: the joint
  // fit's, or block-diagonal from the three two-stage laws. Empty if unknown.
  std::vector<double> model_covariance;
};

ChiGroupFit FitChiGroup(const std::string& label, double fcl, const std::vector<ClmRow>& rows);
ChiFit FitChi(const std::vector<ClmRow>& rows);

struct PhiFitOptions {
  double exponent = 0.45;       // e in phi = phic + k' J^e
  bool fit_exponent = false;
  std::optional<CombinationLaw> fixed_phic;  // from the binary fit
};

struct PhiFit {
  Estimate kprime_f, kprime_nf, b_kprime, exponent;
  Estimate phic_f, phic_nf, b_phic;  // copied (err NaN) when fixed
  std::string phic_source;           // "binary" or "clm"
  bool exponent_fitted = false;
  bool determined = false;
  std::string reason;
  SolverReport solver;
  // The k'(chi) that predictions use: the combination law above, or, when that
  // form is not determined and phic is fixed, k' piecewise linear in chi_f with
  // knots kKprimeKnots (a linear least-squares fit at the fixed exponent).
  ChiLaw kprime_law;
  std::string combination_reason;  // why the combination k' was not used (piecewise only)
  CombinationLaw kprime() const { return {kprime_f.value, kprime_nf.value, b_kprime.value}; }
  CombinationLaw phic() const { return {phic_f.value, phic_nf.value, b_phic.value}; }
};

inline constexpr double kKprimeKnots[] = {0.0, 0.25, 0.5, 0.75, 1.0};

PhiFit FitPhi(const std::vector<ClmRow>& rows, const PhiFitOptions& options);

nlohmann::json ToJson(const ChiGroupFit& g);
nlohmann::json ToJson(const NamedFit& f);
nlohmann::json ToJson(const ChiFit& f);
nlohmann::json ToJson(const PhiFit& f);

}  // namespace dst::fitter
