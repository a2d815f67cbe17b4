// Reading a CLM-series table, with file:line:col validation.
#include <fmt/format.h>

#include <cmath>
#include <optional>

#include "dst/fitter/clm_fit.hpp"

namespace dst::fitter {

std::vector<ClmRow> ReadClmRows(const Table& table, const std::string& fcl_column, const RowPolicy& policy) {
  for (const std::string& name : {fcl_column, std::string("J"), std::string("chi_f"), std::string("phi"),
                                  std::string("eta")})
    table.RequireColumn(name);
  const auto fcl = table.NumericColumnAllowMissing(fcl_column);
  const auto J = table.NumericColumnAllowMissing("J");
  const auto chi = table.NumericColumnAllowMissing("chi_f");
  const auto phi = table.NumericColumnAllowMissing("phi");
  const auto eta = table.NumericColumnAllowMissing("eta");
  std::vector<double> chi_err(table.rows(), kNaN), phi_err(table.rows(), kNaN);
  if (table.HasColumn("chi_f_err")) chi_err = table.NumericColumnAllowMissing("chi_f_err");
  if (table.HasColumn("phi_err")) phi_err = table.NumericColumnAllowMissing("phi_err");
  std::vector<ClmRow> rows;
  for (std::size_t r = 0; r < table.rows(); ++r) {
    std::optional<std::string> problem = table.CheckCell(r, fcl_column, fcl[r], fcl[r] > 0, "must be > 0 (f_cl/Pd)");
    if (!problem) problem = table.CheckCell(r, "J", J[r], J[r] > 0, "must be > 0");
    if (!problem) problem = table.CheckCell(r, "chi_f", chi[r], chi[r] >= 0 && chi[r] <= 1, "must be in [0, 1]");
    if (!problem) problem = table.CheckCell(r, "phi", phi[r], phi[r] > 0 && phi[r] < 1, "must be in (0, 1)");
    if (!problem) problem = table.CheckCell(r, "eta", eta[r], eta[r] > 0, "must be > 0");
    for (auto [name, err] : {std::pair<const char*, double>{"chi_f_err", chi_err[r]}, {"phi_err", phi_err[r]}})
      if (!problem && !std::isnan(err)) problem = table.CheckCell(r, name, err, err > 0, "must be > 0 or empty");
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
