// The committed record of one run (results/runs/<id>/record.json) and how the
// cache decides whether a run is done, failed, running elsewhere or missing.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dst::sweep {

inline constexpr const char* kRecordSchema = "dst.run_record";
inline constexpr int kRecordSchemaVersion = 1;
inline constexpr const char* kSummarySchema = "dst.run_summary";
inline constexpr int kSummarySchemaVersion = 1;

// Where one run's files live below the results folder.
struct RunPaths {
  std::string dir;         // results/runs/<id>
  std::string record;      // record.json: committed; its presence (valid) means done
  std::string run_yaml;    // the resolved run file handed to the engine
  std::string summary;     // summary.json written by `dst run`
  std::string run_h5;      // bulky, not committed
  std::string end_state;   // end_state.h5: committed; a warm start reads it when run.h5 is gone
  std::string checkpoint;  // checkpoint.h5 while running
  std::string log;         // log.txt: the engine's stdout and stderr
  std::string failed;      // failed.json: the last attempt failed (exit code, reason)
  std::string claim;       // claim.lock: held by the process running it
};

RunPaths PathsFor(const std::string& results_dir, const std::string& run_id);

enum class RunState {
  kDone,     // a valid record for this id
  kRunning,  // no record; a live process holds the claim
  kFailed,   // no record; the last attempt failed
  kPartial,  // no record; output of an interrupted or killed attempt
  kInvalid,  // a record that does not hold for this id or schema
  kMissing,  // nothing there
};

const char* ToString(RunState s);

struct RunStatus {
  RunState state = RunState::kMissing;
  std::string reason;  // for --explain: "record.json missing", "schema_version 0 != 1", ...
};

RunStatus InspectRun(const std::string& results_dir, const std::string& run_id);

// Checks summary.json against the engine contract; empty string when valid.
std::string SummaryProblem(const nlohmann::json& summary);
bool IsSuccessfulTermination(const std::string& termination);
// Why a summary measured nothing (termination no_measurement, too few samples,
// an empty band), or empty: such a run never counts as done.
std::string MeasurementProblem(const nlohmann::json& summary);

struct RecordInput {
  std::string id;
  std::vector<std::string> families;
  std::string resolved_yaml;
  std::string warm_start_from;  // id, or empty
  // SHA-256 of the source's record.json when this run finished: a source redone
  // since makes this run stale (records without it predate the rule and are not).
  std::string warm_start_record_sha256;
  nlohmann::json summary;
  // Optional (null: left out): per estimate, what its blocking curve needs
  // (BlockingOfRunFile in executor.cpp), so a report can say how long a run whose
  // error has not converged would have to be.
  nlohmann::json blocking;
  nlohmann::json provenance;
  double wall_seconds = 0;
};

// A run that ended `completed` with run.target_rel_error set but eta's relative
// error still above it: "run.target_rel_error 0.03 not reached: eta relative
// error 0.11", else "". dst run prints it and adds it to summary.json's
// `warnings`; dst status reports it from the record.
std::string TargetErrorWarning(const nlohmann::json& summary, double target_rel_error);

// TargetErrorWarning of a run's record (its target from resolved_yaml), or "".
std::string RecordTargetErrorWarning(const std::string& results_dir, const std::string& run_id);

// The SHA-256 of a run's record.json text, or "" when it has none.
std::string RecordHash(const std::string& results_dir, const std::string& run_id);

// The hash of its warm-start source's record that a run's record holds, or "".
std::string StoredSourceRecordHash(const std::string& results_dir, const std::string& run_id);

// Validates nothing: callers pass a summary that SummaryProblem accepted.
void WriteRecord(const std::string& results_dir, const RecordInput& input);

}  // namespace dst::sweep
