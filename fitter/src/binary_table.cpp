// Reading a binary-series table into groups, with file:line:col validation.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "dst/fitter/binary_fit.hpp"

namespace dst::fitter {

std::string ResolveGroupColumn(const Table& table, const std::string& requested) {
  if (!requested.empty()) {
    table.RequireColumn(requested);
    return requested;
  }
  if (table.HasColumn("group")) return "group";
  if (table.HasColumn("frictional_fraction")) return "frictional_fraction";
  table.RequireColumn("group");  // throws the standard "missing" message
  return "group";
}

std::vector<GroupData> ReadBinaryGroups(const Table& table, const std::string& group_column,
                                          const RowPolicy& policy) {
  const std::string column = ResolveGroupColumn(table, group_column);
  // Check presence of every required column first, in a fixed order, so the
  // message for a missing column does not depend on which cell is bad.
  for (const char* name : {"chi_f", "phi", "eta"}) table.RequireColumn(name);
  const auto labels = table.TextColumn(column);
  // Text that is not a number is always an error (a corrupt table); NaN and
  // out-of-range values are checked per row below, under the row policy.
  const auto chi = table.NumericColumnAllowMissing("chi_f");
  const auto phi = table.NumericColumnAllowMissing("phi");
  const auto eta = table.NumericColumnAllowMissing("eta");
  std::vector<double> eta_err(table.rows(), kNaN);
  if (table.HasColumn("eta_err")) eta_err = table.NumericColumnAllowMissing("eta_err");
  std::vector<double> phi_err(table.rows(), kNaN);
  if (table.HasColumn("phi_err")) phi_err = table.NumericColumnAllowMissing("phi_err");
  if (table.rows() == 0) throw TableError(fmt::format("{}:1:1: table: no data rows", table.path()));
  // Error columns may be empty or nan (no error known); they only weight the fit.

  std::vector<std::string> run_ids;
  if (table.HasColumn("run_id")) run_ids = table.TextColumn("run_id");
  std::map<std::string, GroupData> by_label;
  for (std::size_t r = 0; r < table.rows(); ++r) {
    if (labels[r].empty()) throw TableError(table.CellMessage(r, column, "empty group label"));
    std::optional<std::string> problem;
    if (!problem) problem = table.CheckCell(r, "chi_f", chi[r], chi[r] >= 0 && chi[r] <= 1, "must be in [0, 1]");
    if (!problem) problem = table.CheckCell(r, "phi", phi[r], phi[r] > 0 && phi[r] < 1, "must be in (0, 1)");
    if (!problem) problem = table.CheckCell(r, "eta", eta[r], eta[r] > 0, "must be > 0 (log eta is fitted)");
    if (!problem && !std::isnan(eta_err[r]))
      problem = table.CheckCell(r, "eta_err", eta_err[r], eta_err[r] > 0, "must be > 0 or empty");
    if (!problem && !std::isnan(phi_err[r]))
      problem = table.CheckCell(r, "phi_err", phi_err[r], phi_err[r] >= 0, "must be >= 0 or empty");
    if (problem) {
      if (!policy.skip_invalid_rows) throw TableError(*problem);
      if (policy.skipped) policy.skipped->push_back(*problem);
      continue;
    }
    auto& g = by_label[labels[r]];
    g.label = labels[r];
    g.chi_f.push_back(chi[r]);
    std::string where = fmt::format("{}:{}", table.path(), table.Place(r, table.RequireColumn("eta")).line);
    if (!run_ids.empty() && !run_ids[r].empty()) where += fmt::format(" (run {})", run_ids[r]);
    g.points.push_back({phi[r], eta[r], eta_err[r], phi_err[r], std::move(where)});
  }
  if (by_label.empty()) throw TableError(fmt::format("{}:1:1: table: no valid data rows", table.path()));
  std::vector<GroupData> groups;
  for (auto& [label, g] : by_label) {
    char* end = nullptr;
    const double key = std::strtod(label.c_str(), &end);
    g.sort_key = end == label.c_str() + label.size() ? key : 0.0;
    groups.push_back(std::move(g));
  }
  std::stable_sort(groups.begin(), groups.end(),
                   [](const GroupData& a, const GroupData& b) { return a.sort_key < b.sort_key; });
  return groups;
}

}  // namespace dst::fitter
