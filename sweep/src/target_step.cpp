#include "target_step.hpp"

#include <algorithm>
#include <filesystem>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dst/sweep/files.hpp"
#include "dst/sweep/sha256.hpp"
#include "fitter_source.hpp"
#include "process.hpp"
#include "table.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;

namespace {

std::string InResults(const std::string& results_dir, const std::string& relative) {
  return (fs::path(results_dir) / relative).string();
}

// Files whose content decides whether the target is stale.
std::vector<std::string> InputFiles(const std::string& results_dir, const Workflow& workflow, const Target& t) {
  std::vector<std::string> files;
  if (t.kind == TargetKind::kFigure) {
    files.push_back(t.script);
    // The modules it imports live beside it (scripts/figures/dstfig.py, ...): a
    // change to any of them redraws the figure too.
    std::vector<std::string> modules;
    const fs::path folder = fs::path(t.script).parent_path();
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(folder.empty() ? fs::path(".") : folder, ec)) {
      if (entry.is_regular_file() && entry.path().extension() == ".py" &&
          !fs::equivalent(entry.path(), t.script, ec)) {
        modules.push_back(entry.path().string());
      }
    }
    std::sort(modules.begin(), modules.end());
    files.insert(files.end(), modules.begin(), modules.end());
  }
  for (const std::string& dep : t.depends) {
    const Target* d = workflow.Find(dep);
    if (!d) continue;
    files.push_back(InResults(results_dir, TargetOutput(*d)));
    // A family's table.json says whether its table is partial: a change there is a
    // change of the input even when the rows are the same.
    if (d->kind == TargetKind::kFamily) files.push_back(TableMetadataPath(files.back()));
  }
  return files;
}

// A file's hash, or a folder's (its files' names and hashes, sorted); "" if absent.
std::string ContentHash(const std::string& path) {
  if (fs::is_regular_file(path)) return Sha256Hex(ReadFileText(path).value_or(""));
  if (!fs::is_directory(path)) return "";
  std::vector<std::string> lines;
  for (const auto& entry : fs::recursive_directory_iterator(path)) {
    if (entry.is_regular_file()) {
      lines.push_back(fs::relative(entry.path(), path).string() + " " + Sha256Hex(ReadFileText(entry.path()).value_or("")));
    }
  }
  std::sort(lines.begin(), lines.end());
  return Sha256Hex(fmt::format("{}", fmt::join(lines, "\n")));
}

// The figure script path comes from YAML: a name the OS refuses counts as missing.
bool ScriptExists(const std::string& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

std::string StampPath(const std::string& results_dir, const Target& t) {
  return InResults(results_dir, ".stamps/" + t.name + ".json");
}

// The stamp key of the fitter's code version (fit and predict targets).
constexpr const char* kFitterSourceKey = "fitter_source";

// Why a fit or predict target's stamp is stale by the fitter's version, if it is.
// Stamps of dsts before the fitter_source key recorded the binary's SHA-256 under
// "program": they cannot tell whether the fitter changed, so they are stale.
std::optional<std::string> FitterVersionChange(const nlohmann::json& old, const nlohmann::json& now) {
  if (!now.contains(kFitterSourceKey)) return std::nullopt;
  const nlohmann::json stored = old.value(kFitterSourceKey, nlohmann::json());
  if (stored.is_null() && old.contains("program")) {
    return "its stamp was written by an older dst, keyed on that binary's bytes (\"program\") instead of the "
           "fitter's source (\"fitter_source\")";
  }
  if (!stored.is_string()) return "its stamp records no fitter source version";
  if (stored.get<std::string>() != now[kFitterSourceKey].get<std::string>()) {
    return fmt::format("the fitter's source changed (fitter_source {} → {})", stored.get<std::string>().substr(0, 12),
                       now[kFitterSourceKey].get<std::string>().substr(0, 12));
  }
  return std::nullopt;
}

// A path as a stamp records it: absolute paths (a figure's script and the modules
// beside it) relative to the workflow file's folder, so that the committed stamps
// stay current in a clone or worktree at another path.
std::string PortablePath(const std::string& path, const fs::path& anchor) {
  const fs::path p(path);
  if (!p.is_absolute()) return path;
  const fs::path relative = p.lexically_normal().lexically_relative(anchor);
  return relative.empty() ? path : relative.generic_string();
}

nlohmann::json CurrentStamp(const std::string& results_dir, const Workflow& workflow, const Target& t) {
  const fs::path anchor = fs::absolute(fs::path(workflow.file)).parent_path().lexically_normal();
  nlohmann::json stamp;
  stamp["argv"] = nlohmann::json::array();
  for (const std::string& arg : TargetArgv(results_dir, workflow, t)) stamp["argv"].push_back(PortablePath(arg, anchor));
  // A moved binary is no change, nor a renamed one (a versioned copy, dst-1.2): a fit
  // or prediction is made by this program whatever its file is called, and its
  // version is the fitter's source below. A figure's interpreter keeps its name.
  const bool made_by_dst = t.kind == TargetKind::kFit || t.kind == TargetKind::kPredict;
  stamp["argv"][0] = made_by_dst ? std::string("dst") : fs::path(stamp["argv"][0].get<std::string>()).filename().string();
  nlohmann::json inputs = nlohmann::json::object();
  for (const std::string& f : InputFiles(results_dir, workflow, t)) inputs[PortablePath(f, anchor)] = ContentHash(f);
  stamp["inputs"] = inputs;
  // Fits and predictions are made by this binary's fitter: a changed fitter source
  // refits (the argv names the binary but not its version). Keyed on the source,
  // not the binary's bytes, so a clone built elsewhere finds the stamps current.
  if (t.kind == TargetKind::kFit || t.kind == TargetKind::kPredict) {
    stamp[kFitterSourceKey] = FitterSourceHash();
  }
  return stamp;
}

}  // namespace

std::vector<std::string> TargetArgv(const std::string& results_dir, const Workflow& workflow, const Target& t) {
  const std::string output = InResults(results_dir, TargetOutput(t));
  auto output_of = [&](const std::string& name) { return InResults(results_dir, TargetOutput(*workflow.Find(name))); };
  std::vector<std::string> argv;
  switch (t.kind) {
    case TargetKind::kFit:
      argv = {SelfExecutable(), "fit", t.subkind};
      for (const std::string& dep : t.depends) {
        if (dep != t.binary_fit) argv.push_back(output_of(dep));
      }
      argv.insert(argv.end(), {"-o", output});
      if (!t.binary_fit.empty()) argv.insert(argv.end(), {"--binary", output_of(t.binary_fit)});
      break;
    case TargetKind::kPredict:
      argv = {SelfExecutable(), "predict", output_of(t.fit_target), "-o", output, "--protocol", t.subkind};
      break;
    case TargetKind::kFigure:
      argv = {"/usr/bin/python3", t.script, "--results", results_dir, "--output", output};
      for (const std::string& dep : t.depends) argv.insert(argv.end(), {"--input", output_of(dep)});
      break;
    case TargetKind::kFamily: break;
  }
  argv.insert(argv.end(), t.args.begin(), t.args.end());
  return argv;
}

TargetStaleness TargetIsStale(const std::string& results_dir, const Workflow& workflow, const Target& t) {
  if (t.kind == TargetKind::kFigure && !ScriptExists(t.script)) {
    return {true, fmt::format("figure script {} does not exist", t.script)};
  }
  const std::string output = InResults(results_dir, TargetOutput(t));
  if (!fs::exists(output)) return {true, fmt::format("output {} missing", output)};
  auto text = ReadFileText(StampPath(results_dir, t));
  if (!text) return {true, "no stamp (never built by dst make)"};
  nlohmann::json old = nlohmann::json::parse(*text, nullptr, false);
  nlohmann::json now = CurrentStamp(results_dir, workflow, t);
  if (old.is_discarded() || !old.is_object() || old.value("argv", nlohmann::json()) != now["argv"]) return {true, "its command changed"};
  if (auto why = FitterVersionChange(old, now)) return {true, *why};
  for (auto& [path, hash] : now["inputs"].items()) {
    if (!old["inputs"].contains(path)) return {true, fmt::format("new input {}", path)};
    if (old["inputs"][path] != hash) return {true, fmt::format("input {} changed", path)};
  }
  return {false, "stamp matches its inputs"};
}

bool BuildTarget(const std::string& results_dir, const Workflow& workflow, const Target& t, std::string* why) {
  if (t.kind == TargetKind::kFigure && !ScriptExists(t.script)) {
    *why = fmt::format("figure script {} does not exist (write it, or leave the target out)", t.script);
    return false;
  }
  const std::string output = InResults(results_dir, TargetOutput(t));
  fs::create_directories(fs::path(output).parent_path());
  const std::string log = InResults(results_dir, ".logs/" + t.name + ".log");
  fs::create_directories(fs::path(log).parent_path());
  std::vector<std::string> argv = TargetArgv(results_dir, workflow, t);
  int code = 0;
  try {
    code = RunLogged(argv, log);
  } catch (const std::exception& e) {
    *why = e.what();
    return false;
  }
  if (code != 0) {
    *why = fmt::format("`{}` exited with {}; log: {}", fmt::join(argv, " "), code, log);
    return false;
  }
  if (!fs::exists(output)) {
    *why = fmt::format("`{}` wrote no {}; log: {}", fmt::join(argv, " "), output, log);
    return false;
  }
  WriteFileAtomically(StampPath(results_dir, t), CurrentStamp(results_dir, workflow, t).dump(2) + "\n");
  return true;
}

}  // namespace dst::sweep
