// Reading a CLM-series table, with file:line:col validation.
#include <fmt/format.h>

#include <cmath>
#include <optional>

#include "dst/fitter/clm_fit.hpp"

namespace dst::fitter {

std::vector<ClmRow> read_clm_rows(const Table& table, const std::string& fcl_column, const RowPolicy& policy) {
  for (const std::string& name : {fcl_column, std::string("J"), std::string("chi_f"), std::string("phi"),
                                  std::string("eta")})
    table.require_column(name);
  const auto fcl = table.numeric_column_allow_missing(fcl_column);
  const auto J = table.numeric_column_allow_missing("J");
  const auto chi = table.numeric_column_allow_missing("chi_f");
  const auto phi = table.numeric_column_allow_missing("phi");
  const auto eta = table.numeric_column_allow_missing("eta");
  std::vector<double> chi_err(table.rows(), kNaN), phi_err(table.rows(), kNaN);
  if (table.has_column("chi_f_err")) chi_err = table.numeric_column_allow_missing("chi_f_err");
  if (table.has_column("phi_err")) phi_err = table.numeric_column_allow_missing("phi_err");
  std::vector<ClmRow> rows;
  for (std::size_t r = 0; r < table.rows(); ++r) {
    std::optional<std::string> problem = table.check_cell(r, fcl_column, fcl[r], fcl[r] > 0, "must be > 0 (f_cl/Pd)");
    if (!problem) problem = table.check_cell(r, "J", J[r], J[r] > 0, "must be > 0");
    if (!problem) problem = table.check_cell(r, "chi_f", chi[r], chi[r] >= 0 && chi[r] <= 1, "must be in [0, 1]");
    if (!problem) problem = table.check_cell(r, "phi", phi[r], phi[r] > 0 && phi[r] < 1, "must be in (0, 1)");
    if (!problem) problem = table.check_cell(r, "eta", eta[r], eta[r] > 0, "must be > 0");
    for (auto [name, err] : {std::pair<const char*, double>{"chi_f_err", chi_err[r]}, {"phi_err", phi_err[r]}})
      if (!problem && !std::isnan(err)) problem = table.check_cell(r, name, err, err > 0, "must be > 0 or empty");
    if (problem) {
      if (!policy.skip_invalid_rows) throw TableError(*problem);
      if (policy.skipped) policy.skipped->push_back(*problem);
      continue;
    }
    rows.push_back({fcl[r], J[r], chi[r], phi[r], eta[r], chi_err[r], phi_err[r]});
  }
  if (rows.empty()) throw TableError(fmt::format("{}:1:1: table: no valid data rows", table.path()));
  return rows;
}

}  // namespace dst::fitter
