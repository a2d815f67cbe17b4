#include "table.hpp"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dst/sweep/files.hpp"
#include "dst/sweep/sha256.hpp"
#include "dst/sweep/record.hpp"
#include "dst/sweep/run_file.hpp"

namespace dst::sweep {

namespace {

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

const char* ToString(ColumnType type) {
  switch (type) {
    case ColumnType::kString: return "string";
    case ColumnType::kFloat64: return "float64";
    case ColumnType::kInt64: return "int64";
  }
  return "string";
}

namespace {

// Units of the controls and the measured values (docs/workflows.md, "Tables"): J =
// eta0*gammadot/P and fcl = f_cl/(P d) are dimensionless; stresses are in P under
// pressure control and in f_cl/d under volume control.
constexpr const char* kStressUnit = "P (pressure control) or f_cl/d (volume control)";

// A measured mean and its standard error: two columns of one unit.
void AddMeasured(std::vector<TableColumn>& columns, const std::string& name, const std::string& unit,
                 const std::string& description) {
  columns.push_back({name, unit, description, ColumnType::kFloat64});
  columns.push_back({name + "_err", unit, "standard error of the mean of " + name, ColumnType::kFloat64});
}

std::vector<TableColumn> MakeColumnSpecs() {
  using T = ColumnType;
  std::vector<TableColumn> c = {
      {"run_id", "", "first replica's run id (results/runs/<run_id>)", T::kString},
      {"family", "", "family name", T::kString},
      {"protocol", "", "protocol of the family (docs/workflows.md)", T::kString},
      {"model", "", "friction model", T::kString},
      {"J", "1", "eta0*gammadot/P (volume control: measured)", T::kFloat64},
      {"fcl", "1", "f_cl/(P d) (volume control: measured)", T::kFloat64},
      {"fcl_gd", "1", "f_cl/(gammadot*eta0*d)", T::kFloat64},
      {"frictional_fraction", "1", "fraction of frictional disks (binary model)", T::kFloat64},
      {"phi_target", "1", "imposed area fraction (volume control)", T::kFloat64},
      {"rate", "1", "gammadot*eta0*d/f_cl", T::kFloat64},
      {"D", "1", "D of the d_family protocol, f_cl/(P d) = D (J/J0)^(-alpha)", T::kFloat64},
      {"alpha", "1", "alpha of the d_family protocol", T::kFloat64},
      {"J0", "1", "J0 of the d_family protocol", T::kFloat64},
  };
  AddMeasured(c, "phi", "1", "measured area fraction of the central band");
  AddMeasured(c, "eta", "eta0", "sigma_xy/(eta0*gammadot) in eta0");
  AddMeasured(c, "mu", "1", "sigma_xy/sigma_yy");
  AddMeasured(c, "chi_f", "1", "frictional/all contacts");
  AddMeasured(c, "chi_f_force", "1", "normal force on frictional/on all contacts (nan: run made before the column)");
  AddMeasured(c, "z", "1", "contacts per particle");
  AddMeasured(c, "pressure", kStressUnit, std::string("sigma_yy in ") + kStressUnit);
  c.insert(c.end(), {
      {"strain", "1", "sheared strain", T::kFloat64},
      {"transient_strain", "1", "strain discarded before averaging", T::kFloat64},
      {"measured_time", "eta0/P (pressure control) or eta0 d/f_cl (volume control)", "time averaged over",
       T::kFloat64},
      {"phi_err_converged", "1", "1 when the standard error of phi converged (blocking plateau), else 0; nan: unknown",
       T::kFloat64},
      {"eta_err_converged", "1", "1 when the standard error of eta converged (blocking plateau), else 0; nan: unknown",
       T::kFloat64},
      {"replicas", "1", "seed replicas averaged in this row", T::kInt64},
      {"termination", "", "worst termination among the row's replicas", T::kString},
  });
  return c;
}

// Table-wide notes of table.json.
const std::vector<std::string>& TableNotes() {
  static const std::vector<std::string> notes = {
      "nan = not applicable to this protocol",
      "Volume-control rows give the measured J and fcl.",
      "Rows with replicas >= 2: values are the replicas' means, *_err the larger of sqrt(mean err^2/n) and s/sqrt(n)."};
  return notes;
}

}  // namespace

const std::vector<TableColumn>& TableColumnSpecs() {
  static const std::vector<TableColumn> columns = MakeColumnSpecs();
  return columns;
}

const std::vector<std::string>& TableColumns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const TableColumn& c : TableColumnSpecs()) n.push_back(c.name);
    return n;
  }();
  return names;
}

int OlderPhysicsVersionOfTable(const std::string& results_dir, const std::string& table_path) {
  const auto text = ReadFileText(table_path);
  if (!text) return 0;
  std::istringstream lines(*text);
  bool header_seen = false;
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) {  // the column names; run_id is the first column
      header_seen = true;
      continue;
    }
    const std::string run_id = line.substr(0, line.find(','));
    std::optional<std::string> record_text;
    try {
      record_text = ReadFileText(PathsFor(results_dir, run_id).record);
    } catch (const std::exception&) {
      continue;  // not a regular file: not a record of any version
    }
    if (!record_text) continue;
    const nlohmann::json record = nlohmann::json::parse(*record_text, nullptr, false);
    if (!record.is_object()) continue;
    const int version = record.value("physics_version", 0);
    if (version != 0 && version != dst::kPhysicsVersion) return version;
  }
  return 0;
}

std::string FamilyTablePath(const std::string& results_dir, const Family& family) {
  return (std::filesystem::path(results_dir) / family.name / "table.csv").string();
}

std::string TableMetadataPath(const std::string& table_path) {
  return (std::filesystem::path(table_path).parent_path() / "table.json").string();
}

std::string ReplicaKey(dst::RunConfig config) {
  config.system.seed = 0;
  return CanonicalYaml(config);
}

namespace {

// The control values of a row come from the family (PlannedRun::controls: the exact
// values of the family file, fcl_gd, D, alpha and J0 included, which no run config
// holds); the runs' summaries say what each run imposed. They must agree: a record at
// a run's id was made from that run's config, so a disagreement is a bug in planning
// or in the engine, never data to tabulate.
void CheckControlsAgreeWithSummaries(const PlannedRun& run, const std::vector<nlohmann::json>& summaries) {
  const auto agree = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); };
  const dst::RunConfig& config = run.resolved.config;
  if (config.control.mode != ControlMode::kPressure) return;  // J and fcl_pd are measured there
  for (const auto& summary : summaries) {
    const double J = SummaryNumber(summary, "J");
    if (!agree(J, run.controls.J)) {
      throw std::logic_error(fmt::format("run {}: its summary says J = {}, its family {}", run.id, J, run.controls.J));
    }
    if (HasCriticalLoad(config.friction.model)) {
      const double fcl = SummaryNumber(summary, "fcl_pd");
      if (!agree(fcl, run.controls.fcl)) {
        throw std::logic_error(
            fmt::format("run {}: its summary says f_cl/(P d) = {}, its family {}", run.id, fcl, run.controls.fcl));
      }
    }
  }
}

// One row of the table per replica group (docs/workflows.md, "Tables"). With n >= 2
// replicas the value is their mean and the error the larger of the time-average
// errors' mean (sqrt(mean err^2 / n)) and the replicas' spread (s / sqrt(n)): single
// runs miss fluctuations slower than a part of their length and sample-to-sample
// variation (results/error_bars/), the spread sees both.
std::vector<std::string> ReplicaRow(const std::vector<const PlannedRun*>& runs,
                                    const std::vector<nlohmann::json>& summaries, const Family& family) {
  const PlannedRun& run = *runs.front();
  const std::size_t n = runs.size();
  const auto mean_of = [&](const char* key) {
    double sum = 0;
    for (const auto& s : summaries) sum += SummaryNumber(s, key);
    return sum / static_cast<double>(n);
  };
  CheckControlsAgreeWithSummaries(run, summaries);
  const ControlValues& c = run.controls;
  const bool volume = run.resolved.config.control.mode == ControlMode::kVolume;
  // Volume control imposes phi and rate; J and f_cl/(Pd) follow from the measured pressure.
  const double J = volume ? mean_of("J") : c.J;
  const double fcl = volume ? mean_of("fcl_pd") : c.fcl;
  const double fcl_gd = volume ? (J > 0 ? fcl / J : std::nan("")) : c.fcl_gd;
  std::vector<std::string> row = {run.id, family.name, ToString(family.protocol),
                                  ToString(run.resolved.config.friction.model), Number(J), Number(fcl),
                                  Number(fcl_gd), Number(c.frictional_fraction), Number(c.phi_target),
                                  Number(c.rate), Number(c.D), Number(c.alpha), Number(c.J0)};
  for (const char* key : {"phi", "eta", "mu", "chi_f", "chi_f_force", "z", "pressure"}) {
    const std::string err_key = std::string(key) + "_err";
    const double m = mean_of(key);
    double err = SummaryNumber(summaries.front(), err_key.c_str());
    if (n >= 2) {
      double mean_err2 = 0, spread2 = 0;
      for (const auto& s : summaries) {
        const double e = SummaryNumber(s, err_key.c_str());
        const double d = SummaryNumber(s, key) - m;
        mean_err2 += e * e / static_cast<double>(n);
        spread2 += d * d / static_cast<double>(n - 1);
      }
      err = std::sqrt(std::max(mean_err2, spread2) / static_cast<double>(n));
    }
    row.push_back(Number(m));
    row.push_back(Number(err));
  }
  for (const char* key : {"strain", "transient_strain", "measured_time"}) row.push_back(Number(mean_of(key)));
  // 1: every replica's blocking error reached a plateau; 0: some is a lower bound.
  for (const char* key : {"phi_err_converged", "eta_err_converged"}) {
    bool known = true, all = true;
    for (const auto& s : summaries) {
      known = known && s.contains(key) && s[key].is_boolean();
      all = all && known && s[key].get<bool>();
    }
    row.push_back(known ? (all ? "1" : "0") : "nan");
  }
  row.push_back(std::to_string(n));
  // The group is as good as its worst replica.
  std::string termination = "target_error_reached";
  for (const auto& s : summaries) {
    const std::string t = s.value("termination", "unknown");
    if (t != "target_error_reached" && (termination == "target_error_reached" || t != "completed"))
      termination = t;
  }
  row.push_back(termination);
  assert(row.size() == TableColumnSpecs().size() && "a row has one cell per column of TableColumnSpecs");
  return row;
}

// table.json: what each column of table.csv is, and whether the table lists every run.
// older_physics_version: the rows are an older physics version's (a kept table), 0: this one's.
std::string TableMetadata(const std::string& family, const std::string& csv, std::size_t runs_done,
                          std::size_t runs_total, int older_physics_version = 0) {
  nlohmann::ordered_json meta;
  meta["schema"] = kTableSchema;
  meta["schema_version"] = kTableSchemaVersion;
  meta["table"] = "table.csv";
  meta["table_sha256"] = Sha256Hex(csv);
  meta["family"] = family;
  const bool partial = runs_done < runs_total;
  meta["partial"] = partial;
  meta["runs_done"] = runs_done;
  meta["runs_total"] = runs_total;
  if (partial) meta["partial_reason"] = fmt::format("{} of {} runs done (dst make --no-runs)", runs_done, runs_total);
  if (older_physics_version != 0) meta["physics_version"] = older_physics_version;
  meta["notes"] = TableNotes();
  if (older_physics_version != 0) {
    meta["notes"].push_back(fmt::format(
        "The rows are runs of physics version {}, kept until the family is re-run at version {} (dst make "
        "--no-runs keeps such a table; it rewrote this one from the layout with leading '#' lines, rows unchanged).",
        older_physics_version, dst::kPhysicsVersion));
  }
  meta["columns"] = nlohmann::ordered_json::array();
  for (const TableColumn& c : TableColumnSpecs()) {
    meta["columns"].push_back(
        {{"name", c.name}, {"unit", c.unit}, {"description", c.description}, {"dtype", ToString(c.type)}});
  }
  return meta.dump(2) + "\n";
}

}  // namespace

FamilyTable BuildFamilyTable(const std::string& results_dir, const Family& family, bool only_done) {
  std::size_t done = family.runs.size();
  if (only_done) {
    done = 0;
    for (const PlannedRun& run : family.runs) done += InspectRun(results_dir, run.id).state == RunState::kDone;
  }
  std::string text = fmt::format("{}\n", fmt::join(TableColumns(), ","));
  // Replica groups in the order of their first run (expansion order).
  std::vector<std::string> order;
  std::map<std::string, std::pair<std::vector<const PlannedRun*>, std::vector<nlohmann::json>>> groups;
  for (const PlannedRun& run : family.runs) {
    if (only_done && InspectRun(results_dir, run.id).state != RunState::kDone) continue;
    const RunPaths paths = PathsFor(results_dir, run.id);
    auto record_text = ReadFileText(paths.record);
    nlohmann::json record = record_text ? nlohmann::json::parse(*record_text, nullptr, false) : nlohmann::json();
    if (!record.is_object() || !record.contains("summary")) {
      throw std::runtime_error(fmt::format("run {} has no readable record ({})", run.id, paths.record));
    }
    // Never a number for a run that measured nothing (InspectRun keeps it out of
    // --no-runs tables; this holds for any caller).
    if (std::string why = MeasurementProblem(record["summary"]); !why.empty())
      throw std::runtime_error(fmt::format("run {} is in no table: {}", run.id, why));
    const std::string key = ReplicaKey(run.resolved.config);
    auto [it, inserted] = groups.try_emplace(key);
    if (inserted) order.push_back(key);
    it->second.first.push_back(&run);
    it->second.second.push_back(record["summary"]);
  }
  for (const std::string& key : order) {
    const auto& [runs, summaries] = groups.at(key);
    text += fmt::format("{}\n", fmt::join(ReplicaRow(runs, summaries, family), ","));
  }
  return {text, TableMetadata(family.name, text, done, family.runs.size())};
}

std::optional<FamilyTable> KeptTableInCurrentLayout(const std::string& table_path, const std::string& family,
                                                    int older_physics_version) {
  const auto text = ReadFileText(table_path);
  if (!text || text->empty() || (*text)[0] != '#') return std::nullopt;  // missing, or header-first already
  std::istringstream lines(*text);
  const std::string header = fmt::format("{}", fmt::join(TableColumns(), ","));
  const auto replicas_column = static_cast<std::size_t>(
      std::find(TableColumns().begin(), TableColumns().end(), "replicas") - TableColumns().begin());
  std::string csv;
  std::size_t runs = 0;
  bool partial = false;
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    if (csv.empty()) {
      if (line[0] == '#') {
        partial = partial || line.rfind("# partial", 0) == 0;
        continue;
      }
      if (line != header) return std::nullopt;  // other columns: not this dst's table, left as it is
      csv = line + "\n";
      continue;
    }
    csv += line + "\n";
    // a row stands for `replicas` runs (the count of its replica group)
    std::size_t start = 0;
    for (std::size_t k = 0; k < replicas_column && start != std::string::npos; ++k) {
      start = line.find(',', start);
      if (start != std::string::npos) ++start;
    }
    if (start == std::string::npos) return std::nullopt;
    std::size_t n = 0;
    const char* first = line.data() + start;
    const char* last = line.data() + std::min(line.find(',', start), line.size());
    if (std::from_chars(first, last, n).ec != std::errc() || n == 0) return std::nullopt;
    runs += n;
  }
  if (csv.empty()) return std::nullopt;
  // An old partial table does not say how many runs its family had: one more than it holds keeps it partial.
  return FamilyTable{csv, TableMetadata(family, csv, runs, partial ? runs + 1 : runs, older_physics_version)};
}

bool WriteFamilyTable(const std::string& table_path, const FamilyTable& table) {
  // The CSV first: table.json names its hash, so the pair is whole once both are renamed.
  const bool csv_changed = UpdateFileAtomically(table_path, table.csv);
  const bool metadata_changed = UpdateFileAtomically(TableMetadataPath(table_path), table.metadata);
  return csv_changed || metadata_changed;
}

}  // namespace dst::sweep
