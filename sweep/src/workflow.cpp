#include "dst/sweep/workflow.hpp"

#include "table.hpp"

#include <filesystem>
#include <functional>
#include <map>
#include <set>

#include <fmt/format.h>

#include "identity.hpp"
#include "run_tree.hpp"
#include "schema_validator.hpp"
#include "yaml_scalar.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;

const char* ToString(TargetKind k) {
  switch (k) {
    case TargetKind::kFamily: return "family";
    case TargetKind::kFit: return "fit";
    case TargetKind::kPredict: return "predict";
    case TargetKind::kFigure: return "figure";
  }
  return "?";
}

const Target* Workflow::Find(const std::string& name) const {
  for (const Target& t : targets) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::string TargetOutput(const Target& t) {
  if (t.kind == TargetKind::kFamily) return t.family->name + "/table.csv";
  if (!t.output.empty()) return t.output;
  switch (t.kind) {
    case TargetKind::kFit: return "fits/" + t.name + ".json";
    case TargetKind::kPredict: return "predictions/" + t.name + ".csv";
    case TargetKind::kFigure: return "figures/" + t.name;
    case TargetKind::kFamily: break;
  }
  return t.name;
}

namespace {

SourceLocation At(const std::string& file, const YAML::Node& node) {
  YAML::Mark m = node.Mark();
  if (m.is_null()) return {file, 0, 0};
  return {file, m.line + 1, m.column + 1};
}

// Outputs are written below the results folder and must stay there.
void CheckRelativeOutput(const std::string& file, const YAML::Node& node, const std::string& key) {
  fs::path p(node.Scalar());
  bool escapes = p.is_absolute() || p.empty();
  for (const fs::path& part : p) escapes = escapes || part == ".." || !IsSafeName(part.string());
  if (escapes) {
    throw ConfigError(At(file, node), key,
                      fmt::format("'{}' must be a relative path of [A-Za-z0-9_.-] names inside the results folder",
                                  node.Scalar()));
  }
}

// `results: DIR`, the folder the workflow's runs, tables and targets go to: a
// relative path of safe names, so that a committed workflow writes inside the
// checkout it is run from on every machine (an absolute path or '..' would write
// outside it; --results DIR is the way to a folder elsewhere). A trailing '/' is
// allowed ("results-quick/").
std::string ReadResultsFolder(const std::string& file, const YAML::Node& node) {
  std::string text = node.Scalar();
  while (text.size() > 1 && text.back() == '/') text.pop_back();
  const fs::path p(text);
  bool bad = text.empty() || p.is_absolute();
  for (const fs::path& part : p) bad = bad || !IsSafeName(part.string());
  if (bad) {
    throw ConfigError(At(file, node), "results",
                      fmt::format("'{}' must be a relative path of [A-Za-z0-9_.-] names without '..' (relative to "
                                  "the current directory; use --results DIR for a folder elsewhere)",
                                  node.Scalar()));
  }
  return text;
}

std::vector<std::string> Strings(const YAML::Node& list) {
  std::vector<std::string> out;
  if (list) {
    for (const YAML::Node& item : list) out.push_back(item.Scalar());
  }
  return out;
}

Target ReadTarget(const std::string& file, const std::string& name, const YAML::Node& node, const SourceLocation& where,
                  const ExpansionLimits& limits) {
  const fs::path folder = fs::path(file).parent_path();
  Target t;
  t.name = name;
  t.where = where;
  if (!IsSafeName(name)) {
    throw ConfigError(where, "targets." + name, "a target name must match [A-Za-z0-9_.-]+ without '..'");
  }
  t.is_default = !node["default"] || ReadScalar(node["default"]).boolean;
  int kinds = (node["family"] ? 1 : 0) + (node["predict"] ? 1 : 0) + (node["figure"] ? 1 : 0) +
              (node["fit"] && !node["predict"] ? 1 : 0);
  if (kinds != 1) {
    throw ConfigError(where, "targets." + name, "needs exactly one of family, fit, predict, figure");
  }
  if (node["output"]) CheckRelativeOutput(file, node["output"], "targets." + name + ".output");
  t.output = node["output"] ? node["output"].Scalar() : "";
  t.args = Strings(node["args"]);
  if (node["family"]) {
    t.kind = TargetKind::kFamily;
    fs::path family_file = folder / node["family"].Scalar();
    std::error_code ec;  // a path the OS refuses (too long, ...) is a configuration error too
    if (!fs::exists(family_file, ec)) {
      throw ConfigError(At(file, node["family"]), "targets." + name + ".family",
                        ec && ec != std::errc::no_such_file_or_directory
                            ? fmt::format("{}: '{}'", ec.message(), node["family"].Scalar())
                            : fmt::format("'{}' does not exist", node["family"].Scalar()));
    }
    t.family = LoadFamilyFile(family_file.lexically_normal().string(), limits);
  } else if (node["predict"]) {
    t.kind = TargetKind::kPredict;
    t.subkind = node["predict"].Scalar();
    if (!node["fit"]) throw ConfigError(where, "targets." + name + ".fit", "a predict target names its fit target");
    t.fit_target = node["fit"].Scalar();
    t.depends.push_back(t.fit_target);
  } else if (node["fit"]) {
    t.kind = TargetKind::kFit;
    t.subkind = node["fit"].Scalar();
    t.depends = Strings(node["tables"]);
    if (t.depends.empty()) throw ConfigError(where, "targets." + name + ".tables", "a fit target needs tables");
    if (node["binary_fit"]) {
      t.binary_fit = node["binary_fit"].Scalar();
      t.depends.push_back(t.binary_fit);
    }
  } else {
    t.kind = TargetKind::kFigure;
    t.script = fs::absolute(folder / node["figure"].Scalar()).lexically_normal().string();
    t.depends = Strings(node["inputs"]);
  }
  if (t.kind != TargetKind::kFigure && node["inputs"]) {
    for (const std::string& extra : Strings(node["inputs"])) t.depends.push_back(extra);
  }
  // A family's table path is checked with the family (LoadFamilyFile).
  if (t.kind != TargetKind::kFamily) {
    if (auto problem = ResultsPathProblem(TargetOutput(t))) {
      if (node["output"]) throw ConfigError(At(file, node["output"]), "targets." + name + ".output", *problem);
      throw ConfigError(where, "targets." + name,
                        fmt::format("a name of {} characters (its output is {}/) {}", name.size(),
                                    fs::path(TargetOutput(t)).parent_path().string(), *problem));
    }
  }
  return t;
}

// Two targets writing one file (two outputs, or an output that is a family's
// table), or one writing inside another's file, would overwrite each other's
// products: refused before anything runs, naming both.
void CheckDistinctOutputs(const std::vector<Target>& targets) {
  std::map<std::string, const Target*> by_output;
  for (const Target& t : targets) {
    // A family writes its table and the table's table.json beside it.
    std::vector<std::string> outputs = {fs::path(TargetOutput(t)).lexically_normal().generic_string()};
    if (t.kind == TargetKind::kFamily) outputs.push_back(TableMetadataPath(outputs.front()));
    for (const std::string& output : outputs) {
      auto [it, fresh] = by_output.emplace(output, &t);
      if (fresh) continue;
      const Target& first = *it->second;
      throw ConfigError(t.where, "targets." + t.name,
                        fmt::format("writes '{}', which target '{}'{} writes too: give one of them another output",
                                    output, first.name, first.kind == TargetKind::kFamily ? " (its table)" : ""));
    }
  }
  for (const auto& [output, target] : by_output) {
    for (fs::path folder = fs::path(output).parent_path(); !folder.empty(); folder = folder.parent_path()) {
      auto file = by_output.find(folder.generic_string());
      if (file == by_output.end()) continue;
      throw ConfigError(target->where, "targets." + target->name,
                        fmt::format("writes '{}', inside '{}', the file of target '{}'", output, file->first,
                                    file->second->name));
    }
  }
}

// Orders targets so each follows what it needs; reports unknown names and cycles.
std::vector<Target> DependencyOrder(std::vector<Target> targets) {
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < targets.size(); ++i) index[targets[i].name] = i;
  std::vector<int> mark(targets.size(), 0);  // 0 new, 1 visiting, 2 placed
  std::vector<Target> ordered;
  std::function<void(std::size_t)> visit = [&](std::size_t i) {
    if (mark[i] == 2) return;
    if (mark[i] == 1) throw ConfigError(targets[i].where, "targets." + targets[i].name, "depends on itself (a cycle)");
    mark[i] = 1;
    for (const std::string& dep : targets[i].depends) {
      auto it = index.find(dep);
      if (it == index.end()) {
        std::vector<std::string> names;
        for (const Target& t : targets) names.push_back(t.name);
        std::string message = fmt::format("depends on unknown target '{}'", dep);
        if (auto near = ClosestMatch(dep, names)) message += fmt::format(" (did you mean '{}'?)", *near);
        throw ConfigError(targets[i].where, "targets." + targets[i].name, message);
      }
      visit(it->second);
    }
    mark[i] = 2;
    ordered.push_back(targets[i]);
  };
  for (std::size_t i = 0; i < targets.size(); ++i) visit(i);
  return ordered;
}

SlurmOptions ReadSlurm(const YAML::Node& node) {
  SlurmOptions s;
  if (!node) return s;
  if (node["partition"]) s.partition = node["partition"].Scalar();
  if (node["account"]) s.account = node["account"].Scalar();
  if (node["time"]) s.time = node["time"].Scalar();
  if (node["memory"]) s.memory = node["memory"].Scalar();
  if (node["runs_per_task"]) s.runs_per_task = static_cast<int>(*ReadInt64(node["runs_per_task"]));
  if (node["max_parallel"]) s.max_parallel = static_cast<int>(*ReadInt64(node["max_parallel"]));
  return s;
}

}  // namespace

Workflow LoadWorkflow(const std::string& path, const ExpansionLimits& limits) {
  YAML::Node root = ParseYamlFile(path);
  Workflow w;
  w.file = path;
  if (root.IsMap() && root["family"]) {
    Target t;
    t.family = LoadFamilyFile(path, limits);
    t.name = t.family->name;
    t.where = {path, 1, 1};
    w.name = t.name;
    w.targets.push_back(std::move(t));
    return w;
  }
  if (!root.IsDefined() || root.IsNull()) throw ConfigError({path, 1, 1}, "", "empty workflow file");
  if (auto finding = ValidateAgainstSchema(root, "workflow.schema.json")) {
    RunTreeSource source;
    source.origin_file = path;
    throw ConfigError(LocateKey(source, finding->key_path, finding->mark),
                      finding->key_path.empty() ? "(top level)" : finding->key_path, finding->message);
  }
  w.name = root["workflow"].Scalar();
  if (!IsSafeName(w.name)) {
    throw ConfigError(At(path, root["workflow"]), "workflow", "the name must match [A-Za-z0-9_.-]+ without '..'");
  }
  w.slurm = ReadSlurm(root["slurm"]);
  if (root["results"]) {
    w.results_dir = ReadResultsFolder(path, root["results"]);
    w.results_where = At(path, root["results"]);
  }
  std::vector<Target> targets;
  std::map<std::string, std::string> family_owner;
  for (auto it = root["targets"].begin(); it != root["targets"].end(); ++it) {
    Target t = ReadTarget(path, it->first.Scalar(), it->second, At(path, it->first), limits);
    if (t.kind == TargetKind::kFamily) {
      auto [owner, fresh] = family_owner.emplace(t.family->name, t.name);
      if (!fresh) {
        throw ConfigError(t.where, "targets." + t.name,
                          fmt::format("family '{}' is already target '{}': tables would collide", t.family->name,
                                      owner->second));
      }
    }
    targets.push_back(std::move(t));
  }
  CheckDistinctOutputs(targets);
  w.targets = DependencyOrder(std::move(targets));
  w.default_targets = Strings(root["default_targets"]);
  for (const std::string& name : w.default_targets) {
    if (!w.Find(name)) throw ConfigError(At(path, root["default_targets"]), "default_targets", "unknown target '" + name + "'");
  }
  return w;
}

std::vector<const Target*> SelectTargets(const Workflow& workflow, const std::vector<std::string>& names) {
  std::set<std::string> wanted;
  std::function<void(const std::string&)> want = [&](const std::string& name) {
    const Target* t = workflow.Find(name);
    if (!t) {
      std::vector<std::string> all;
      for (const Target& x : workflow.targets) all.push_back(x.name);
      std::string message = "no such target";
      if (auto near = ClosestMatch(name, all)) message += fmt::format(" (did you mean '{}'?)", *near);
      throw ConfigError({workflow.file, 0, 0}, name, message);
    }
    if (!wanted.insert(name).second) return;
    for (const std::string& dep : t->depends) want(dep);
  };
  if (!names.empty()) {
    for (const std::string& n : names) want(n);
  } else if (!workflow.default_targets.empty()) {
    for (const std::string& n : workflow.default_targets) want(n);
  } else {
    for (const Target& t : workflow.targets) {
      if (t.is_default) want(t.name);
    }
  }
  std::vector<const Target*> out;
  for (const Target& t : workflow.targets) {
    if (wanted.count(t.name)) out.push_back(&t);
  }
  return out;
}

}  // namespace dst::sweep
