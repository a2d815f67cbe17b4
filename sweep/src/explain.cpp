#include "explain.hpp"
#include <algorithm>
#include <filesystem>
#include <limits>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dst/sweep/files.hpp"
#include "dst/sweep/record.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;

std::map<std::string, std::string> FlattenCanonicalYaml(const std::string& yaml) {
  std::map<std::string, std::string> flat;
  std::string section;
  std::size_t start = 0;
  while (start < yaml.size()) {
    std::size_t end = yaml.find('\n', start);
    if (end == std::string::npos) end = yaml.size();
    const std::string line = yaml.substr(start, end - start);
    start = end + 1;
    if (line.empty()) continue;
    if (line[0] != ' ') {
      section = line.substr(0, line.find(':'));
      continue;
    }
    const std::size_t first = line.find_first_not_of(' ');
    const std::size_t colon = line.find(": ", first);
    if (colon == std::string::npos) continue;
    flat[section + "." + line.substr(first, colon - first)] = line.substr(colon + 2);
  }
  return flat;
}

namespace {

std::vector<std::string> Changes(const std::string& old_yaml, const std::string& new_yaml) {
  const auto before = FlattenCanonicalYaml(old_yaml), after = FlattenCanonicalYaml(new_yaml);
  std::vector<std::string> changes;
  for (const auto& [key, value] : after) {
    auto it = before.find(key);
    const std::string old_value = it == before.end() ? "(absent)" : it->second;
    if (old_value != value) changes.push_back(fmt::format("{}: {} → {}", key, old_value, value));
  }
  for (const auto& [key, value] : before) {
    if (!after.count(key)) changes.push_back(fmt::format("{}: {} → (absent)", key, value));
  }
  return changes;
}

struct StoredRecord {
  std::string id;
  std::vector<std::string> families;
  std::string resolved_yaml;
  std::string warm_start_from;
};

std::vector<StoredRecord> SupersededRecords(const std::string& results_dir, const std::set<std::string>& current_ids) {
  std::vector<StoredRecord> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(results_dir) / "runs", ec)) {
    const std::string id = entry.path().filename().string();
    if (current_ids.count(id)) continue;
    std::optional<std::string> text;
    try {
      text = ReadFileText(PathsFor(results_dir, id).record);
    } catch (const std::exception&) {
      continue;  // not a regular file: dst status names it, --explain passes it by
    }
    if (!text) continue;
    nlohmann::json record = nlohmann::json::parse(*text, nullptr, false);
    if (!record.is_object() || !record.value("resolved_yaml", nlohmann::json()).is_string() ||
        !record.value("families", nlohmann::json()).is_array())
      continue;
    StoredRecord r{id, {}, record["resolved_yaml"].get<std::string>(), ""};
    for (const auto& f : record["families"]) {
      if (f.is_string()) r.families.push_back(f.get<std::string>());
    }
    if (record.value("warm_start_from", nlohmann::json()).is_string()) r.warm_start_from = record["warm_start_from"];
    out.push_back(std::move(r));
  }
  std::sort(out.begin(), out.end(), [](const StoredRecord& a, const StoredRecord& b) { return a.id < b.id; });
  return out;
}

}  // namespace

std::string DescribeConfigChange(const std::string& old_yaml, const std::string& new_yaml) {
  return fmt::format("{}", fmt::join(Changes(old_yaml, new_yaml), ", "));
}

std::map<std::string, std::string> ExplainNewRuns(const std::string& results_dir,
                                                  const std::set<std::string>& current_ids,
                                                  const std::vector<RunTask>& new_runs) {
  std::map<std::string, std::string> explained;
  if (new_runs.empty()) return explained;
  const std::vector<StoredRecord> stored = SupersededRecords(results_dir, current_ids);
  for (const RunTask& task : new_runs) {
    const StoredRecord* best = nullptr;
    std::vector<std::string> best_changes;
    std::size_t fewest = std::numeric_limits<std::size_t>::max();
    for (const StoredRecord& r : stored) {
      const bool same_family = std::any_of(r.families.begin(), r.families.end(), [&](const std::string& f) {
        return std::find(task.families.begin(), task.families.end(), f) != task.families.end();
      });
      if (!same_family) continue;
      std::vector<std::string> changes = Changes(r.resolved_yaml, task.run.resolved.resolved_yaml);
      if (r.warm_start_from != task.run.warm_start_from_id) {
        changes.push_back(fmt::format("warm_start_from: {} → {}", r.warm_start_from.empty() ? "(none)" : r.warm_start_from,
                                      task.run.warm_start_from_id.empty() ? "(none)" : task.run.warm_start_from_id));
      }
      if (changes.size() < fewest) {
        fewest = changes.size();
        best = &r;
        best_changes = std::move(changes);
      }
    }
    if (best) {
      explained[task.run.id] = fmt::format("differs from the stored record {}: {}", best->id,
                                           best_changes.empty() ? "(only its id)" : fmt::format("{}", fmt::join(best_changes, ", ")));
    }
  }
  return explained;
}

}  // namespace dst::sweep
