// Reading a CLM-series table, with file:line:col validation.
#include <fmt/format.h>

#include <cmath>

#include "dst/fitter/clm_fit.hpp"

namespace dst::fitter {

std::vector<ClmRow> read_clm_rows(const Table& table, const std::string& fcl_column) {
  for (const std::string& name : {fcl_column, std::string("J"), std::string("chi_f"), std::string("phi"),
                                  std::string("eta")})
    table.require_column(name);
  const auto fcl = table.numeric_column(fcl_column);
  const auto J = table.numeric_column("J");
  const auto chi = table.numeric_column("chi_f");
  const auto phi = table.numeric_column("phi");
  const auto eta = table.numeric_column("eta");
  std::vector<double> chi_err(table.rows(), kNaN), phi_err(table.rows(), kNaN);
  if (table.has_column("chi_f_err")) chi_err = table.numeric_column_allow_missing("chi_f_err");
  if (table.has_column("phi_err")) phi_err = table.numeric_column_allow_missing("phi_err");
  std::vector<ClmRow> rows;
  for (std::size_t r = 0; r < table.rows(); ++r) {
    if (!(fcl[r] > 0))
      throw TableError(table.cell_message(r, fcl_column, fmt::format("{} must be > 0 (f_cl/Pd)", fcl[r])));
    if (!(J[r] > 0)) throw TableError(table.cell_message(r, "J", fmt::format("{} must be > 0", J[r])));
    if (!(chi[r] >= 0 && chi[r] <= 1))
      throw TableError(table.cell_message(r, "chi_f", fmt::format("{} must be in [0, 1]", chi[r])));
    if (!(phi[r] > 0 && phi[r] < 1))
      throw TableError(table.cell_message(r, "phi", fmt::format("{} must be in (0, 1)", phi[r])));
    if (!(eta[r] > 0)) throw TableError(table.cell_message(r, "eta", fmt::format("{} must be > 0", eta[r])));
    for (auto [name, err] : {std::pair<const char*, double>{"chi_f_err", chi_err[r]}, {"phi_err", phi_err[r]}})
      if (!std::isnan(err) && !(err > 0 && std::isfinite(err)))
        throw TableError(table.cell_message(r, name, fmt::format("{} must be > 0 or empty", err)));
    rows.push_back({fcl[r], J[r], chi[r], phi[r], eta[r], chi_err[r], phi_err[r]});
  }
  if (rows.empty()) throw TableError(fmt::format("{}:1:1: table: no data rows", table.path()));
  return rows;
}

}  // namespace dst::fitter
