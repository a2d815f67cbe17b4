#include "warm_start_inputs.hpp"

#include <algorithm>
#include <filesystem>

#include <fmt/format.h>

#include "dst/engine/end_state.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/sweep/record.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;

namespace {

bool Exists(const std::string& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

}  // namespace

WarmStartInput FindWarmStartInput(const std::string& results_dir, const std::string& source_id) {
  const RunPaths source = PathsFor(results_dir, source_id);
  // run.h5 first: the same state, and a damaged one makes its run not done
  // (InspectRun), so it is redone before anything starts from it.
  if (Exists(source.run_h5)) return {fs::absolute(source.run_h5).string(), "", false};
  if (!Exists(source.end_state)) return {"", "it has neither run.h5 nor end_state.h5", false};
  // A damaged end state never starts a run: the source runs again instead. Its
  // schema is left to the engine, which names the file if it is not an end state.
  if (std::string why = dst::RunFileCorruption(source.end_state); !why.empty())
    return {"", "it has no run.h5 and its end_state.h5 is damaged: " + why, false};
  return {fs::absolute(source.end_state).string(), "", true};
}

std::string WarmStartSourceProblem(const std::string& results_dir, const std::string& run_id,
                                   const std::string& source_id, const RunStatus& source_status) {
  if (source_status.state != RunState::kDone)
    return fmt::format("its warm-start source {} is not done ({})", source_id, source_status.reason);
  const std::string stored = StoredSourceRecordHash(results_dir, run_id);
  if (!stored.empty() && stored != RecordHash(results_dir, source_id))
    return fmt::format("its warm-start source {} was redone since it ran", source_id);
  if (Exists(PathsFor(results_dir, run_id).run_h5) && FindWarmStartInput(results_dir, source_id).path.empty())
    return fmt::format("its warm-start source {} lost its run.h5 and has no intact end_state.h5", source_id);
  return "";
}

bool LacksEndState(const std::string& results_dir, const std::string& run_id) {
  const RunPaths paths = PathsFor(results_dir, run_id);
  if (!Exists(paths.run_h5)) return false;
  return !Exists(paths.end_state) || !dst::RunFileCorruption(paths.end_state).empty();
}

void WriteEndStateFromRunFile(const std::string& results_dir, const std::string& run_id, dst::ControlMode mode) {
  const RunPaths paths = PathsFor(results_dir, run_id);
  dst::EndState end = dst::ReadEndState(paths.run_h5);
  end.control_mode = mode;
  dst::WriteEndState(paths.end_state, end);
}

std::string EndStateStartNote(const std::string& results_dir, const RunTask& task, const std::vector<RunTask>& to_run) {
  const std::string& source = task.run.warm_start_from_id;
  if (source.empty() ||
      std::any_of(to_run.begin(), to_run.end(), [&](const RunTask& other) { return other.run.id == source; }))
    return "";
  return FindWarmStartInput(results_dir, source).from_end_state ? "; warm-starts from the end_state.h5 of " + source
                                                                 : "";
}

std::string DescribeEndStatesToWrite(const std::vector<PlannedRun>& runs, bool dry_run, bool explain) {
  std::vector<std::string> ids;
  for (const PlannedRun& run : runs) ids.push_back(run.id);
  return fmt::format("{} end_state.h5 of {} done run(s) from their run.h5{}", dry_run ? "would write" : "write",
                     ids.size(), explain ? fmt::format(": {}", fmt::join(ids, " ")) : "");
}

void WriteMissingEndStates(const std::string& results_dir, const std::vector<PlannedRun>& runs) {
  std::size_t written = 0;
  for (const PlannedRun& run : runs) {
    try {
      // Cheap: the /checkpoint group of a run.h5 the make has just checked.
      WriteEndStateFromRunFile(results_dir, run.id, run.resolved.config.control.mode);
      ++written;
    } catch (const std::exception& e) {
      fmt::print(stderr, "warning: no end_state.h5 for {}: {}\n", run.id, e.what());
    }
  }
  if (written > 0) fmt::print("wrote end_state.h5 of {} done run(s) from their run.h5\n", written);
}

}  // namespace dst::sweep
