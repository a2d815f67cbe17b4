#include "continuation.hpp"

#include <filesystem>
#include <map>
#include <mutex>
#include <vector>

#include <nlohmann/json.hpp>

#include "dst/engine/simulation.hpp"
#include "warm_start_inputs.hpp"
#include "dst/sweep/files.hpp"
#include "dst/sweep/record.hpp"
#include "dst/sweep/run_file.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;

namespace {

struct Candidate {
  std::string id;
  dst::RunConfig config;  // as its run.yaml says (initial.from included)
};

// A config with its stopping keys blanked and, for a warm start, its source named
// by id rather than by path: equal keys are the candidates ContinuationProblem checks.
std::string Fingerprint(dst::RunConfig c, const std::string& warm_start_from) {
  c.run.strain = 0;
  c.run.max_time = 0;
  if (!warm_start_from.empty()) c.initial.from.clear();
  return CanonicalYaml(c) + "\nwarm_start_from=" + warm_start_from;
}

using Index = std::multimap<std::string, Candidate>;

// Every run folder with a record, a run.h5 and a run.yaml that loads.
Index BuildIndex(const std::string& results_dir) {
  Index index;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(results_dir) / "runs", ec)) {
    const RunPaths paths = PathsFor(results_dir, entry.path().filename().string());
    if (!fs::exists(paths.record) || !fs::exists(paths.run_h5) || !fs::exists(paths.run_yaml)) continue;
    try {
      const nlohmann::json record = nlohmann::json::parse(ReadFileText(paths.record).value_or(""));
      const std::string warm = record.value("warm_start_from", "");
      const dst::RunConfig config = LoadRunFile(paths.run_yaml).config;
      index.emplace(Fingerprint(config, warm), Candidate{entry.path().filename().string(), config});
    } catch (const std::exception&) {
      // not a run to go on from (an older layout, a damaged file): ignore it
    }
  }
  return index;
}

}  // namespace

std::string FindRunToContinue(const std::string& results_dir, const RunTask& task, const dst::RunConfig& config) {
  static std::mutex mutex;
  static std::map<std::string, Index> indexes;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = indexes.find(results_dir);
  if (it == indexes.end()) it = indexes.emplace(results_dir, BuildIndex(results_dir)).first;
  std::string best;
  double best_cap = -1;
  auto [first, last] = it->second.equal_range(Fingerprint(config, task.run.warm_start_from_id));
  for (auto c = first; c != last; ++c) {
    if (c->second.id == task.run.id || !ContinuationProblem(c->second.config, config).empty()) continue;
    // Checked now, not when the index was built: a run cleaned since has no run.h5.
    if (!fs::exists(PathsFor(results_dir, c->second.id).run_h5) ||
        InspectRun(results_dir, c->second.id).state != RunState::kDone)
      continue;
    const double cap = ShearLength(c->second.config);
    if (cap > best_cap) best = c->second.id, best_cap = cap;
  }
  return best;
}

std::string PlannedContinuation(const std::string& results_dir, const RunTask& task) {
  if (task.forced || fs::exists(AttemptPaths(results_dir, task).checkpoint)) return "";
  dst::RunConfig config = task.run.resolved.config;
  if (!task.run.warm_start_from_id.empty()) {
    // The file PrepareRun names: a candidate that started from the other one has
    // another initial.from, and ContinuationProblem refuses it.
    const WarmStartInput source = FindWarmStartInput(results_dir, task.run.warm_start_from_id);
    if (source.path.empty()) return "";
    config.initial.from = source.path;
  }
  return FindRunToContinue(results_dir, task, config);
}

}  // namespace dst::sweep
