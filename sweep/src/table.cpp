#include "dst/sweep/table.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dst/sweep/files.hpp"
#include "dst/sweep/record.hpp"

namespace dst::sweep {

namespace {

constexpr const char* kUnitsLine =
    "# J = eta0*gammadot/P; fcl = f_cl/(P d); fcl_gd = f_cl/(gammadot*eta0*d); rate = gammadot*eta0*d/f_cl; "
    "phi_target = imposed area fraction (volume control); phi = measured area fraction of the central band; "
    "eta = sigma_xy/(eta0*gammadot) in eta0; mu = sigma_xy/sigma_yy; chi_f = frictional/all contacts; "
    "z = contacts per particle; pressure = sigma_yy in P (pressure control) or f_cl/d (volume control); "
    "strain = sheared strain; *_err = standard error of the mean; nan = not applicable to this protocol. "
    "Volume-control rows give the measured J and fcl.";

std::string Number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buffer[64];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, end);
}

double SummaryNumber(const nlohmann::json& summary, const char* key) {
  if (!summary.contains(key) || !summary[key].is_number()) return std::nan("");
  return summary[key].get<double>();
}

}  // namespace

const std::vector<std::string>& TableColumns() {
  static const std::vector<std::string> columns = {
      "run_id", "family", "protocol", "model", "J", "fcl", "fcl_gd", "frictional_fraction", "phi_target", "rate",
      "D", "alpha", "J0", "phi", "phi_err", "eta", "eta_err", "mu", "mu_err", "chi_f", "chi_f_err", "z", "z_err",
      "pressure", "pressure_err", "strain", "transient_strain", "measured_time", "phi_err_converged",
      "eta_err_converged", "termination"};
  return columns;
}

std::string FamilyTablePath(const std::string& results_dir, const Family& family) {
  return (std::filesystem::path(results_dir) / family.name / "table.csv").string();
}

std::string BuildFamilyTable(const std::string& results_dir, const Family& family, bool only_done) {
  std::string text = std::string(kUnitsLine) + "\n";
  if (only_done) {
    std::size_t done = 0;
    for (const PlannedRun& run : family.runs) done += InspectRun(results_dir, run.id).state == RunState::kDone;
    if (done < family.runs.size())
      text += fmt::format("# partial: {} of {} runs done (dst make --no-runs)\n", done, family.runs.size());
  }
  text += fmt::format("{}\n", fmt::join(TableColumns(), ","));
  for (const PlannedRun& run : family.runs) {
    if (only_done && InspectRun(results_dir, run.id).state != RunState::kDone) continue;
    const RunPaths paths = PathsFor(results_dir, run.id);
    auto record_text = ReadFileText(paths.record);
    nlohmann::json record = record_text ? nlohmann::json::parse(*record_text, nullptr, false) : nlohmann::json();
    if (!record.is_object() || !record.contains("summary")) {
      throw std::runtime_error(fmt::format("run {} has no readable record ({})", run.id, paths.record));
    }
    const nlohmann::json& s = record["summary"];
    const ControlValues& c = run.controls;
    const bool volume = run.resolved.config.control.mode == ControlMode::kVolume;
    // Volume control imposes phi and rate; J and f_cl/(Pd) follow from the measured pressure.
    const double J = volume ? SummaryNumber(s, "J") : c.J;
    const double fcl = volume ? SummaryNumber(s, "fcl_pd") : c.fcl;
    const double fcl_gd = volume ? (J > 0 ? fcl / J : std::nan("")) : c.fcl_gd;
    std::vector<std::string> row = {run.id, family.name, ToString(family.protocol),
                                    ToString(run.resolved.config.friction.model), Number(J), Number(fcl),
                                    Number(fcl_gd), Number(c.frictional_fraction), Number(c.phi_target),
                                    Number(c.rate), Number(c.D), Number(c.alpha), Number(c.J0)};
    for (const char* key : {"phi", "phi_err", "eta", "eta_err", "mu", "mu_err", "chi_f", "chi_f_err", "z", "z_err",
                            "pressure", "pressure_err", "strain", "transient_strain", "measured_time"}) {
      row.push_back(Number(SummaryNumber(s, key)));
    }
    // 1: the blocking error reached a plateau; 0: a lower bound (docs/physics.md).
    for (const char* key : {"phi_err_converged", "eta_err_converged"})
      row.push_back(s.contains(key) && s[key].is_boolean() ? (s[key].get<bool>() ? "1" : "0") : "nan");
    row.push_back(s.value("termination", "unknown"));
    text += fmt::format("{}\n", fmt::join(row, ","));
  }
  return text;
}

}  // namespace dst::sweep
