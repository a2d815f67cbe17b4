#include "dst/sweep/find.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dst/sweep/config_error.hpp"
#include "dst/sweep/files.hpp"
#include "dst/sweep/record.hpp"
#include "run_tree.hpp"
#include "schema_validator.hpp"
#include "dst/sweep/workflow.hpp"
#include "yaml_scalar.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;

FindQuery ParseFindQuery(const std::vector<std::string>& terms) {
  FindQuery query;
  const std::vector<std::string>& keys = RunKeyPaths();
  for (std::size_t i = 0; i < terms.size(); ++i) {
    const std::string& term = terms[i];
    const int index = static_cast<int>(i) + 1;
    const std::size_t equals = term.find('=');
    if (equals == std::string::npos || equals == 0) throw ConfigError({"find", index, 1}, term, "expected section.key=value");
    const std::string key = term.substr(0, equals);
    if (!std::binary_search(keys.begin(), keys.end(), key)) {
      std::string message = "unknown key";
      if (auto near = ClosestMatch(key, keys)) message += fmt::format(" (did you mean '{}'?)", *near);
      throw ConfigError({"find", index, 1}, key, message);
    }
    YAML::Node value = ParseYamlText(term.substr(equals + 1), "find");
    if (!value.IsScalar()) throw ConfigError({"find", index, static_cast<int>(equals) + 2}, key, "expected a scalar value");
    query.emplace_back(key, value);
  }
  return query;
}

namespace {

bool SameValue(const YAML::Node& stored, const YAML::Node& wanted) {
  if (!stored.IsScalar()) return false;
  const ScalarReading a = ReadScalar(stored), b = ReadScalar(wanted);
  const auto numeric = [](ScalarKind k) { return k == ScalarKind::kInteger || k == ScalarKind::kNumber; };
  if (numeric(a.kind) && numeric(b.kind)) return a.number == b.number;
  if (a.kind != b.kind) return false;
  if (a.kind == ScalarKind::kBoolean) return a.boolean == b.boolean;
  return stored.Scalar() == wanted.Scalar();
}

struct Candidate {
  std::string id;
  std::string run_yaml;
  std::string families;
  std::string label;
};

std::vector<Candidate> WorkflowCandidates(const Workflow& workflow) {
  std::vector<Candidate> out;
  std::map<std::string, std::size_t> index_of;
  for (const Target& t : workflow.targets) {
    if (t.kind != TargetKind::kFamily) continue;
    for (const PlannedRun& run : t.family->runs) {
      if (auto it = index_of.find(run.id); it != index_of.end()) {
        out[it->second].families += "," + t.family->name;
        continue;
      }
      index_of[run.id] = out.size();
      out.push_back({run.id, run.resolved.resolved_yaml, t.family->name, run.label});
    }
  }
  return out;
}

// Every run folder: the record's resolved_yaml and families, else the run.yaml
// an attempt was given (a failed or running run).
std::vector<Candidate> FolderCandidates(const std::string& results_dir) {
  std::vector<Candidate> out;
  const fs::path runs = fs::path(results_dir) / "runs";
  std::error_code ec;
  if (!fs::is_directory(runs, ec)) return out;
  for (const auto& entry : fs::directory_iterator(runs, ec)) {
    if (!entry.is_directory()) continue;
    const std::string id = entry.path().filename().string();
    const RunPaths paths = PathsFor(results_dir, id);
    Candidate c{id, "", "", ""};
    if (auto text = ReadFileText(paths.record)) {
      nlohmann::json record = nlohmann::json::parse(*text, nullptr, false);
      if (record.is_object() && record.value("resolved_yaml", nlohmann::json()).is_string()) {
        c.run_yaml = record["resolved_yaml"].get<std::string>();
        if (record.contains("families") && record["families"].is_array()) {
          for (const auto& f : record["families"]) {
            if (f.is_string()) c.families += (c.families.empty() ? "" : ",") + f.get<std::string>();
          }
        }
      }
    }
    if (c.run_yaml.empty()) c.run_yaml = ReadFileText(paths.run_yaml).value_or("");
    if (!c.run_yaml.empty()) out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.id < b.id; });
  return out;
}

}  // namespace

bool MatchesQuery(const std::string& run_yaml, const FindQuery& query) {
  YAML::Node root;
  try {
    root = YAML::Load(run_yaml);
  } catch (const YAML::Exception&) {
    return false;
  }
  if (!root.IsMap()) return false;
  for (const auto& [key, wanted] : query) {
    const std::size_t dot = key.find('.');
    const YAML::Node section = root[key.substr(0, dot)];
    if (!section || !section.IsMap()) return false;
    const YAML::Node stored = section[key.substr(dot + 1)];
    if (!stored || !SameValue(stored, wanted)) return false;
  }
  return true;
}

int Find(const std::string& workflow_path, const std::vector<std::string>& terms, const MakeOptions& options) {
  FindQuery query;
  std::vector<Candidate> candidates;
  // Without a workflow: --results, else results/; with one, its `results:` too.
  std::string results = options.results_dir.empty() ? "results" : options.results_dir;
  try {
    query = ParseFindQuery(terms);
    if (workflow_path.empty()) {
      candidates = FolderCandidates(results);
    } else {
      const Workflow workflow = LoadWorkflow(workflow_path, {options.max_runs, options.command_line_max_runs});
      results = ChooseResultsFolder(workflow, options.results_dir).path;
      candidates = WorkflowCandidates(workflow);
    }
  } catch (const ConfigError& e) {
    fmt::print(stderr, "{}\n", e.what());
    return 2;
  }
  int matches = 0;
  for (const Candidate& c : candidates) {
    if (!MatchesQuery(c.run_yaml, query)) continue;
    ++matches;
    const RunStatus status = InspectRun(results, c.id);
    const char* state = ToString(status.state);
    fmt::print("{} {:<7} {} {}{}\n", c.id, state, PathsFor(results, c.id).dir, c.families,
               c.label.empty() ? "" : " " + c.label);
  }
  if (matches == 0) {
    fmt::print(stderr, "no run {} matches {}\n",
               workflow_path.empty() ? "under " + results : "of " + workflow_path, fmt::join(terms, " "));
    return 1;
  }
  return 0;
}

}  // namespace dst::sweep
