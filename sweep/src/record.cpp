#include "dst/sweep/record.hpp"

#include <optional>

#include <cmath>
#include <filesystem>
#include <limits>

#include <yaml-cpp/yaml.h>

#include <fmt/format.h>

#include "dst/engine/config.hpp"
#include "dst/engine/end_state.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/engine/summary.hpp"
#include "claim.hpp"
#include "dst/sweep/files.hpp"
#include "dst/sweep/sha256.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;

RunPaths PathsFor(const std::string& results_dir, const std::string& run_id) {
  RunPaths p;
  p.dir = (fs::path(results_dir) / "runs" / run_id).string();
  auto in = [&](const char* name) { return (fs::path(p.dir) / name).string(); };
  p.record = in("record.json");
  p.run_yaml = in("run.yaml");
  p.summary = in("summary.json");
  p.run_h5 = in("run.h5");
  p.end_state = in(dst::kEndStateFileName);
  p.checkpoint = in("checkpoint.h5");
  p.log = in("log.txt");
  p.failed = in("failed.json");
  p.claim = in("claim.lock");
  return p;
}

const char* ToString(RunState s) {
  switch (s) {
    case RunState::kDone: return "done";
    case RunState::kRunning: return "running";
    case RunState::kFailed: return "failed";
    case RunState::kPartial: return "partial";
    case RunState::kInvalid: return "invalid";
    case RunState::kMissing: return "missing";
  }
  return "?";
}

bool IsSuccessfulTermination(const std::string& termination) {
  return termination == "completed" || termination == "target_error_reached";
}

std::string SummaryProblem(const nlohmann::json& summary) {
  if (!summary.is_object()) return "not a JSON object";
  if (summary.value("schema", "") != kSummarySchema) return "schema is not dst.run_summary";
  if (!summary.contains("schema_version") || !summary["schema_version"].is_number_integer() ||
      summary["schema_version"].get<int>() != kSummarySchemaVersion) {
    return fmt::format("schema_version is not {}", kSummarySchemaVersion);
  }
  static const char* kNumbers[] = {"phi", "phi_err", "eta", "eta_err", "mu", "mu_err", "chi_f", "chi_f_err",
                                   "z", "z_err", "pressure", "pressure_err", "J", "fcl_pd", "rate", "strain",
                                   "steps", "wall_seconds", "transient_strain"};
  for (const char* key : kNumbers) {
    // nlohmann writes NaN as null: accept it, the table prints nan.
    if (!summary.contains(key) || !(summary[key].is_number() || summary[key].is_null())) {
      return fmt::format("key {} missing or not a number", key);
    }
  }
  if (!summary.contains("termination") || !summary["termination"].is_string()) return "termination missing";
  return "";
}

std::string MeasurementProblem(const nlohmann::json& summary) {
  if (summary.value("termination", "") == ToString(Termination::kNoMeasurement))
    return summary.value("message", "no measurement");
  // Older engines ended such runs "completed": fewer samples than an error bar
  // needs, or a band with no disk area in it (phi exactly 0, or NaN).
  if (summary.contains("samples") && summary["samples"].is_number() &&
      summary["samples"].get<double>() < static_cast<double>(kMinMeasuredSamples))
    return fmt::format("measured nothing: {} sample(s) after the transient, fewer than {}",
                       summary["samples"].dump(), kMinMeasuredSamples);
  if (!summary.contains("phi") || !summary["phi"].is_number() || !(summary["phi"].get<double>() > 0.0))
    return fmt::format("measured nothing: phi is {} (an empty band; lower system.excluded_layers)",
                       summary.contains("phi") ? summary["phi"].dump() : "missing");
  return "";
}

namespace {

RunStatus InspectRecord(const std::string& path, const std::string& run_id) {
  auto text = ReadFileText(path);
  if (!text) return {RunState::kMissing, "record.json missing"};
  nlohmann::json record = nlohmann::json::parse(*text, nullptr, false);
  if (record.is_discarded() || !record.is_object()) return {RunState::kInvalid, "record.json does not parse"};
  if (record.value("schema", "") != kRecordSchema) return {RunState::kInvalid, "record.json has another schema"};
  if (record.value("schema_version", -1) != kRecordSchemaVersion) {
    return {RunState::kInvalid, fmt::format("record schema_version {} != {}", record.value("schema_version", -1),
                                            kRecordSchemaVersion)};
  }
  if (record.value("id", "") != run_id) return {RunState::kInvalid, "record.json names another id"};
  if (record.value("physics_version", -1) != dst::kPhysicsVersion) {
    return {RunState::kInvalid, fmt::format("physics_version {} != {}", record.value("physics_version", -1),
                                            dst::kPhysicsVersion)};
  }
  if (!record.contains("summary") || !SummaryProblem(record["summary"]).empty()) {
    return {RunState::kInvalid, "record.json summary invalid"};
  }
  std::string termination = record["summary"]["termination"].get<std::string>();
  if (!IsSuccessfulTermination(termination)) return {RunState::kInvalid, "record.json termination " + termination};
  if (std::string why = MeasurementProblem(record["summary"]); !why.empty())
    return {RunState::kInvalid, "record.json " + why};
  return {RunState::kDone, "record.json valid"};
}

}  // namespace

namespace {

RunStatus InspectRunFiles(const std::string& results_dir, const std::string& run_id) {
  RunPaths p = PathsFor(results_dir, run_id);
  RunStatus record = InspectRecord(p.record, run_id);
  if (record.state == RunState::kDone) {
    // A valid record beside a damaged run.h5 is never trusted (a warm start would
    // read it): the run is redone. No run.h5 at all (a fresh clone) is fine.
    std::error_code ec;
    if (fs::exists(fs::symlink_status(p.run_h5, ec)))
      if (std::string why = RunFileCorruption(p.run_h5); !why.empty())
        return {RunState::kInvalid, "run.h5 is damaged: " + why};
  }
  if (record.state == RunState::kDone || record.state == RunState::kInvalid) return record;
  if (!fs::exists(p.dir)) return {RunState::kMissing, "never run (no results/runs/<id>/)"};
  if (ClaimHolderAlive(p.claim)) return {RunState::kRunning, "claimed by " + ReadClaimHolder(p.claim)};
  // A claim left by a holder believed gone: the next dst make takes it over.
  const std::string stale_claim = fs::exists(p.claim) ? "; claim.lock " + ReadClaimHolder(p.claim) : "";
  if (fs::exists(p.failed)) {
    auto failed = nlohmann::json::parse(ReadFileText(p.failed).value_or("{}"), nullptr, false);
    std::string why = failed.is_object() ? failed.value("reason", "failed") : "failed";
    return {RunState::kFailed, "last attempt failed: " + why + stale_claim};
  }
  if (fs::exists(p.checkpoint) || fs::exists(p.summary) || fs::exists(p.log)) {
    return {RunState::kPartial, "an earlier attempt stopped before its record was written" + stale_claim};
  }
  return {RunState::kMissing, "record.json missing" + stale_claim};
}

}  // namespace

RunStatus InspectRun(const std::string& results_dir, const std::string& run_id) {
  try {
    return InspectRunFiles(results_dir, run_id);
  } catch (const std::exception& e) {
    // A record, claim or failed.json that is not a regular file (ReadFileText
    // names it): this run is broken, the others are not.
    return {RunState::kInvalid, e.what()};
  }
}

std::string TargetErrorWarning(const nlohmann::json& summary, double target_rel_error) {
  if (!(target_rel_error > 0) || !summary.is_object() || summary.value("termination", "") != "completed") return "";
  const nlohmann::json eta = summary.value("eta", nlohmann::json()), err = summary.value("eta_err", nlohmann::json());
  // nlohmann writes NaN as null: an error bar that could not be computed misses the target too.
  const double rel = eta.is_number() && err.is_number() && eta.get<double>() != 0
                         ? err.get<double>() / std::abs(eta.get<double>())
                         : std::numeric_limits<double>::quiet_NaN();
  if (rel <= target_rel_error) return "";
  return fmt::format("run.target_rel_error {} not reached: eta relative error {:.3g}", target_rel_error, rel);
}

namespace {
// The record's text, or nothing when it is missing or not a regular file (which
// InspectRun reports as the run's state; these helpers only annotate).
std::optional<std::string> RecordTextIfReadable(const std::string& results_dir, const std::string& run_id) {
  try {
    return ReadFileText(PathsFor(results_dir, run_id).record);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}
}  // namespace

std::string RecordTargetErrorWarning(const std::string& results_dir, const std::string& run_id) {
  auto text = RecordTextIfReadable(results_dir, run_id);
  if (!text) return "";
  nlohmann::json record = nlohmann::json::parse(*text, nullptr, false);
  if (!record.is_object() || !record.value("resolved_yaml", nlohmann::json()).is_string()) return "";
  try {
    const YAML::Node run = YAML::Load(record["resolved_yaml"].get<std::string>())["run"];
    if (!run || !run["target_rel_error"]) return "";
    return TargetErrorWarning(record.value("summary", nlohmann::json()), run["target_rel_error"].as<double>());
  } catch (const YAML::Exception&) {
    return "";
  }
}

std::string RecordHash(const std::string& results_dir, const std::string& run_id) {
  auto text = RecordTextIfReadable(results_dir, run_id);
  return text ? Sha256Hex(*text) : "";
}

std::string StoredSourceRecordHash(const std::string& results_dir, const std::string& run_id) {
  auto text = RecordTextIfReadable(results_dir, run_id);
  if (!text) return "";
  nlohmann::json record = nlohmann::json::parse(*text, nullptr, false);
  if (!record.is_object() || !record.contains("warm_start_record_sha256") ||
      !record["warm_start_record_sha256"].is_string())
    return "";
  return record["warm_start_record_sha256"].get<std::string>();
}

void WriteRecord(const std::string& results_dir, const RecordInput& input) {
  nlohmann::ordered_json record;
  record["schema"] = kRecordSchema;
  record["schema_version"] = kRecordSchemaVersion;
  record["id"] = input.id;
  record["physics_version"] = dst::kPhysicsVersion;
  record["families"] = input.families;
  record["warm_start_from"] = input.warm_start_from;
  if (!input.warm_start_record_sha256.empty()) record["warm_start_record_sha256"] = input.warm_start_record_sha256;
  record["resolved_yaml"] = input.resolved_yaml;
  record["summary"] = input.summary;
  if (!input.blocking.is_null()) record["blocking"] = input.blocking;
  record["provenance"] = input.provenance;
  record["wall_seconds"] = input.wall_seconds;
  WriteFileAtomically(PathsFor(results_dir, input.id).record, record.dump(2) + "\n");
}

}  // namespace dst::sweep
