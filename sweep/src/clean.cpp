#include "dst/sweep/clean.hpp"

#include <algorithm>
#include <filesystem>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "claim.hpp"
#include "dst/sweep/config_error.hpp"
#include "dst/sweep/make.hpp"
#include "process.hpp"
#include "dst/sweep/record.hpp"
#include "dst/sweep/workflow.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> TreeWorkflows() {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator("workflows", ec)) {
    const std::string ext = entry.path().extension().string();
    if (entry.is_regular_file() && (ext == ".yaml" || ext == ".yml")) files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Run ids with a git-tracked file under results/runs/, or nullopt when git cannot
// say (not installed): then every folder counts as committed.
std::optional<std::set<std::string>> CommittedRuns(const std::string& results_dir) {
  std::string inside;
  try {
    if (RunCapture({"git", "-C", results_dir, "rev-parse", "--is-inside-work-tree"}, &inside) != 0) {
      return std::set<std::string>{};  // not a repository: nothing is committed
    }
    std::string listing;
    if (RunCapture({"git", "-C", results_dir, "ls-files", "-z", "--", "runs"}, &listing) != 0) return std::nullopt;
    std::set<std::string> ids;
    std::size_t start = 0;
    while (start < listing.size()) {
      std::size_t end = listing.find('\0', start);
      if (end == std::string::npos) end = listing.size();
      const fs::path path(listing.substr(start, end - start));
      start = end + 1;
      auto it = path.begin();
      if (it != path.end() && *it == "runs" && ++it != path.end()) ids.insert(it->string());
    }
    return ids;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

namespace {

struct CleanTally {
  std::size_t superseded = 0, removed = 0, kept = 0;
  bool ok = true;
};

// One results folder: its run folders that no loaded workflow refers to.
CleanTally CleanFolder(const std::string& results_dir, const std::set<std::string>& referenced,
                       const CleanOptions& options) {
  CleanTally tally;
  const fs::path runs = fs::path(results_dir) / "runs";
  std::vector<std::string> superseded;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(runs, ec)) {
    if (entry.is_directory() && !referenced.count(entry.path().filename().string()))
      superseded.push_back(entry.path().filename().string());
  }
  std::sort(superseded.begin(), superseded.end());
  tally.superseded = superseded.size();
  const auto committed = CommittedRuns(results_dir);
  for (const std::string& id : superseded) {
    const RunPaths paths = PathsFor(results_dir, id);
    if (ClaimHolderAlive(paths.claim)) {
      fmt::print("keep {}: claimed by {}\n", paths.dir, ReadClaimHolder(paths.claim));
      ++tally.kept;
      continue;
    }
    const bool is_committed = !committed || committed->count(id);
    if (is_committed && !options.include_committed) {
      fmt::print("keep {}: {} (--include-committed removes it)\n", paths.dir,
                 committed ? "it holds committed files" : "git cannot tell whether it is committed");
      ++tally.kept;
      continue;
    }
    if (options.dry_run) {
      fmt::print("would remove {}{}\n", paths.dir, is_committed ? " (committed)" : "");
      ++tally.removed;
      continue;
    }
    fs::remove_all(paths.dir, ec);
    if (ec) {
      fmt::print(stderr, "cannot remove {}: {}\n", paths.dir, ec.message());
      tally.ok = false;
      continue;
    }
    fmt::print("removed {}{}\n", paths.dir, is_committed ? " (committed: git rm or commit the deletion)" : "");
    ++tally.removed;
  }
  return tally;
}

}  // namespace

int CleanSuperseded(const CleanOptions& options) {
  const std::vector<std::string> workflows = options.workflows.empty() ? TreeWorkflows() : options.workflows;
  if (workflows.empty()) {
    fmt::print(stderr, "dst clean: no workflow given and none under workflows/: every run would look superseded\n");
    return 2;
  }
  // A run id is kept in every folder when any workflow refers to it: ids are
  // content hashes, so a run one workflow shares with another is the same run.
  std::set<std::string> referenced;
  // The folders to clean, as `dst make` would choose them for each workflow.
  std::vector<ResultsFolder> folders;
  for (const std::string& file : workflows) {
    try {
      const Workflow w = LoadWorkflow(file, options.limits);
      for (const Target& t : w.targets) {
        if (t.kind != TargetKind::kFamily) continue;
        for (const PlannedRun& run : t.family->runs) referenced.insert(run.id);
      }
      const ResultsFolder folder = ChooseResultsFolder(w, options.results_dir);
      const bool seen = std::any_of(folders.begin(), folders.end(), [&](const ResultsFolder& f) {
        return fs::path(f.path).lexically_normal() == fs::path(folder.path).lexically_normal();
      });
      if (!seen) folders.push_back(folder);
    } catch (const ConfigError& e) {
      fmt::print(stderr, "{}\ndst clean: nothing removed (a workflow that does not load refers to runs too)\n",
                 e.what());
      return 2;
    }
  }
  bool ok = true;
  for (const ResultsFolder& folder : folders) {
    fmt::print("results folder: {} ({})\n", folder.path, folder.origin);
    const CleanTally tally = CleanFolder(folder.path, referenced, options);
    fmt::print("{} run folder(s) in {} that none of {} workflow(s) refers to: {} {}, {} kept\n", tally.superseded,
               folder.path, workflows.size(), tally.removed, options.dry_run ? "would be removed" : "removed",
               tally.kept);
    ok = ok && tally.ok;
  }
  return ok ? 0 : 1;
}

}  // namespace dst::sweep
