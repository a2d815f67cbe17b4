// Reading a binary-series table into groups, with file:line:col validation.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "dst/fitter/binary_fit.hpp"

namespace dst::fitter {

std::string resolve_group_column(const Table& table, const std::string& requested) {
  if (!requested.empty()) {
    table.require_column(requested);
    return requested;
  }
  if (table.has_column("group")) return "group";
  if (table.has_column("frictional_fraction")) return "frictional_fraction";
  table.require_column("group");  // throws the standard "missing" message
  return "group";
}

std::vector<GroupData> read_binary_groups(const Table& table, const std::string& group_column) {
  const std::string column = resolve_group_column(table, group_column);
  // Check presence of every required column first, in a fixed order, so the
  // message for a missing column does not depend on which cell is bad.
  for (const char* name : {"chi_f", "phi", "eta"}) table.require_column(name);
  const auto labels = table.text_column(column);
  const auto chi = table.numeric_column("chi_f");
  const auto phi = table.numeric_column("phi");
  const auto eta = table.numeric_column("eta");
  std::vector<double> eta_err(table.rows(), kNaN);
  if (table.has_column("eta_err")) eta_err = table.numeric_column_allow_missing("eta_err");
  if (table.rows() == 0) throw TableError(fmt::format("{}:1:1: table: no data rows", table.path()));

  std::map<std::string, GroupData> by_label;
  for (std::size_t r = 0; r < table.rows(); ++r) {
    if (labels[r].empty()) throw TableError(table.cell_message(r, column, "empty group label"));
    if (!(eta[r] > 0))
      throw TableError(table.cell_message(r, "eta", fmt::format("{} must be > 0 (log eta is fitted)", eta[r])));
    if (!(phi[r] > 0 && phi[r] < 1))
      throw TableError(table.cell_message(r, "phi", fmt::format("{} must be in (0, 1)", phi[r])));
    if (!(chi[r] >= 0 && chi[r] <= 1))
      throw TableError(table.cell_message(r, "chi_f", fmt::format("{} must be in [0, 1]", chi[r])));
    if (!std::isnan(eta_err[r]) && !(eta_err[r] > 0 && std::isfinite(eta_err[r])))
      throw TableError(table.cell_message(r, "eta_err", fmt::format("{} must be > 0 or empty", eta_err[r])));
    auto& g = by_label[labels[r]];
    g.label = labels[r];
    g.chi_f.push_back(chi[r]);
    g.points.push_back({phi[r], eta[r], eta_err[r]});
  }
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
