// One run's life: its folder prepared, the runner started, its exit code and
// summary.json turned into a record (done) or failed.json (failed).
#include "dst/sweep/executor.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "claim.hpp"
#include "continuation.hpp"
#include "warm_start_inputs.hpp"
#include "dst/engine/blocking.hpp"
#include "dst/engine/end_state.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/sweep/files.hpp"
#include "process.hpp"
#include "dst/sweep/record.hpp"
#include "dst/sweep/run_file.hpp"
#include "dst/version.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

std::string NowUtc() {
  std::time_t t = std::time(nullptr);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buffer;
}

void WriteFailed(const RunPaths& paths, int exit_code, const std::string& reason) {
  nlohmann::ordered_json failed;
  failed["exit_code"] = exit_code;
  failed["reason"] = reason;
  failed["time"] = NowUtc();
  failed["host"] = HostName();
  WriteFileAtomically(paths.failed, failed.dump(2) + "\n");
}

// Exit codes of `dst run` (app/commands.hpp plus 3 for an interruption).
constexpr int kRunOk = 0;
constexpr int kRunFailed = 1;
constexpr int kRunBadInput = 2;
constexpr int kRunInterrupted = 3;

}  // namespace

std::string DefaultRunner() {
  if (const char* env = std::getenv("DST_RUNNER"); env && *env) return env;
  return SelfExecutable();
}

std::string LastLogLine(const std::string& log) {
  std::string tail = ReadFileTail(log, 16384);
  if (const std::size_t header = tail.rfind("# dst make "); header != std::string::npos) tail.erase(0, header);
  std::string last;
  std::size_t begin = 0;
  while (begin < tail.size()) {
    std::size_t end = tail.find('\n', begin);
    if (end == std::string::npos) end = tail.size();
    std::string line = tail.substr(begin, end - begin);
    // A progress line on a terminal redraws itself with \r: its last state counts.
    if (const std::size_t cr = line.rfind('\r'); cr != std::string::npos) line.erase(0, cr + 1);
    if (line.rfind("\033[K", 0) == 0) line.erase(0, 3);
    if (line.find_first_not_of(" \t") != std::string::npos && line.rfind("# dst make ", 0) != 0) last = line;
    begin = end + 1;
  }
  return last;
}

RunPaths AttemptPaths(const std::string& results_dir, const RunTask& task) {
  RunPaths paths = PathsFor(results_dir, task.run.id);
  if (!task.forced) return paths;
  const fs::path dir = fs::path(paths.dir) / "forced";
  paths.dir = dir.string();
  paths.run_yaml = (dir / "run.yaml").string();
  paths.summary = (dir / "summary.json").string();
  paths.run_h5 = (dir / "run.h5").string();
  paths.end_state = (dir / dst::kEndStateFileName).string();
  paths.checkpoint = (dir / "checkpoint.h5").string();
  paths.failed = (dir / "failed.json").string();
  return paths;
}

std::vector<std::string> PrepareRun(const std::string& results_dir, const RunTask& task, const std::string& runner) {
  const RunPaths paths = AttemptPaths(results_dir, task);
  fs::create_directories(paths.dir);
  RunConfig config = task.run.resolved.config;
  if (!task.run.warm_start_from_id.empty()) {
    // Either file: the id names the source by id, and the record keeps the
    // configuration without initial.from, so neither depends on which it is.
    const WarmStartInput source = FindWarmStartInput(results_dir, task.run.warm_start_from_id);
    if (source.path.empty())
      throw std::runtime_error(fmt::format("warm-start source {}: {}", task.run.warm_start_from_id, source.problem));
    config.initial.from = source.path;
  }
  WriteFileAtomically(paths.run_yaml, CanonicalYaml(config));
  // A summary from an earlier attempt must never be read as this attempt's.
  std::error_code ec;
  fs::remove(paths.summary, ec);
  std::vector<std::string> argv = {runner, "run", paths.run_yaml, "-o", paths.dir};
  // A run with nothing to resume goes on from a finished shorter run of the same
  // state point when there is one (a raised run.max_time): the engine makes it only
  // where it gives a straight run's bits (docs/workflows.md, "Longer runs").
  std::string continued;
  if (const std::string from = PlannedContinuation(results_dir, task); !from.empty()) {
    argv.insert(argv.end(), {"--continue-from", PathsFor(results_dir, from).dir});
    continued = ", going on from " + from;
  }
  std::ofstream(paths.log, std::ios::app) << fmt::format("# dst make {}: {} run {} -o {} ({}{})\n", NowUtc(), runner,
                                                         paths.run_yaml, paths.dir, task.reason, continued);
  return argv;
}

namespace {

// What each summary error's blocking curve needs (`dst show --blocking`, in short):
// the level it levelled off at (or its last level, plateau_found false) and the
// samples from which a plateau there counts as converged (kMinPlateauBlocks blocks
// after it). With the summary's samples and measured strain this says how long a
// run whose error has not converged would have to be. A run file that cannot be
// read (a test's fake runner writes none) gives null: the record leaves it out.
nlohmann::json BlockingOfRunFile(const std::string& run_h5) {
  try {
    const RunArchive run = ReadRunArchive(run_h5);
    nlohmann::json out = nlohmann::json::object();
    for (const char* name : {"phi", "eta", "mu", "chi_f"}) {
      const BlockingCurve c = MeasuredBlocking(run, name);
      if (c.levels.empty()) continue;
      out[name] = {{"converged", c.converged},
                   {"plateau_found", c.plateau_found},
                   {"plateau_block_size", c.levels[c.plateau].block_size},
                   {"samples_needed", c.samples_needed}};
    }
    return out;
  } catch (const std::exception&) {
    return nullptr;
  }
}

FinishedRun FinishRunOrThrow(const std::string& results_dir, const RunTask& task, int exit_code,
                             double wall_seconds, const std::string& runner) {
  const RunPaths paths = AttemptPaths(results_dir, task);
  const RunPaths home = PathsFor(results_dir, task.run.id);
  FinishedRun finished;
  finished.wall_seconds = wall_seconds;
  if (exit_code == kRunInterrupted || exit_code == 128 + SIGTERM || exit_code == 128 + SIGINT ||
      exit_code == 128 + SIGHUP) {
    finished.outcome = RunOutcome::kInterrupted;
    finished.reason = "interrupted; the next dst make resumes it from its checkpoint";
    return finished;
  }
  nlohmann::json summary;
  std::string problem = "summary.json missing";
  if (auto text = ReadFileText(paths.summary)) {
    summary = nlohmann::json::parse(*text, nullptr, false);
    problem = summary.is_discarded() ? "summary.json does not parse" : SummaryProblem(summary);
  }
  if (exit_code == kRunOk && problem.empty()) {
    std::string termination = summary["termination"].get<std::string>();
    const std::string unmeasured = MeasurementProblem(summary);
    if (IsSuccessfulTermination(termination) && unmeasured.empty()) {
      RecordInput record;
      record.id = task.run.id;
      record.families = task.families;
      record.resolved_yaml = task.run.resolved.resolved_yaml;
      record.warm_start_from = task.run.warm_start_from_id;
      if (!task.run.warm_start_from_id.empty())
        record.warm_start_record_sha256 = RecordHash(results_dir, task.run.warm_start_from_id);
      record.summary = summary;
      record.blocking = BlockingOfRunFile(paths.run_h5);
      record.wall_seconds = wall_seconds;
      record.provenance = {{"git_describe", summary.value("git_describe", "unknown")},
                           {"sweep_git_describe", dst::kGitDescribe},
                           {"runner", runner},
                           {"host", HostName()},
                           {"finished", NowUtc()}};
      std::error_code ec;
      if (task.forced) {
        // The forced attempt succeeded: its files replace the finished run's,
        // the record last (until then the old record stands).
        if (fs::exists(paths.run_h5)) fs::rename(paths.run_h5, home.run_h5);
        // The end state goes with its run.h5: the old one, left beside the new
        // run.h5, would start warm starts from the old state once run.h5 is gone.
        if (fs::exists(paths.end_state))
          fs::rename(paths.end_state, home.end_state);
        else
          fs::remove(home.end_state, ec);
        fs::rename(paths.summary, home.summary);
        fs::remove(home.checkpoint, ec);
      }
      // Only a run another run may start from keeps its end state: the file is
      // committed (~70 KB), and outside warm-start families run.h5 holds the same.
      if (!task.in_warm_start_family) fs::remove(home.end_state, ec);
      WriteRecord(results_dir, record);
      fs::remove(home.failed, ec);
      if (task.forced) fs::remove_all(paths.dir, ec);
      finished.outcome = RunOutcome::kDone;
      return finished;
    }
    problem = unmeasured.empty() ? "termination " + termination : "termination " + termination + ", " + unmeasured;
  }
  finished.outcome = RunOutcome::kFailed;
  // Without a summary the run's error is only in its log: quote it.
  const std::string own_error = LastLogLine(paths.log);
  const std::string quoted = own_error.empty() ? "" : ": " + own_error;
  if (exit_code == kRunFailed && problem.empty()) {
    finished.reason = fmt::format("{}: {}", summary.value("termination", "failed"), summary.value("message", ""));
  } else if (exit_code == kRunBadInput) {
    finished.reason = "the engine rejected its input (exit 2)" + quoted;
  } else if (exit_code == kRunOk) {
    finished.reason = "exit 0 but " + problem;
  } else if (exit_code > 128) {
    finished.reason = fmt::format("killed by signal {}", exit_code - 128);
  } else if (!own_error.empty()) {
    finished.reason = fmt::format("exit code {}{}", exit_code, quoted);
  } else {
    finished.reason = fmt::format("exit code {}{}", exit_code, problem.empty() ? "" : "; " + problem);
  }
  WriteFailed(paths, exit_code, finished.reason);
  return finished;
}

}  // namespace

FinishedRun FinishRun(const std::string& results_dir, const RunTask& task, int exit_code, double wall_seconds,
                      const std::string& runner) {
  try {
    return FinishRunOrThrow(results_dir, task, exit_code, wall_seconds, runner);
  } catch (const std::exception& e) {
    // The record or failed.json could not be written (a full disk, a record.json
    // that is a directory): this run failed, and the sweep goes on with the others.
    FinishedRun failed{RunOutcome::kFailed, e.what(), wall_seconds};
    try {
      WriteFailed(AttemptPaths(results_dir, task), exit_code, e.what());
    } catch (const std::exception&) {
      // nothing more can be written there; the message still reaches dst make
    }
    return failed;
  }
}

FinishedRun ExecuteOne(const std::string& results_dir, const RunTask& task, const std::string& runner) {
  const RunPaths paths = PathsFor(results_dir, task.run.id);
  try {
    if (!TryClaim(paths.claim)) return {RunOutcome::kClaimedElsewhere, "claimed by " + ReadClaimHolder(paths.claim), 0};
  } catch (const std::exception& e) {
    return {RunOutcome::kFailed, e.what(), 0};
  }
  if (!task.forced && InspectRun(results_dir, task.run.id).state == RunState::kDone) {
    ReleaseClaim(paths.claim);  // finished by someone else since it was planned
    return {RunOutcome::kDone, "done by another process", 0};
  }
  FinishedRun finished;
  try {
    auto start = Clock::now();
    std::vector<std::string> argv = PrepareRun(results_dir, task, runner);
    pid_t pid = SpawnLogged(argv, paths.log);
    RecordClaimWorker(paths.claim, pid);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    int code = ExitCodeOf(status);
    finished = FinishRun(results_dir, task, code, std::chrono::duration<double>(Clock::now() - start).count(), runner);
  } catch (const std::exception& e) {
    WriteFailed(paths, -1, e.what());
    finished = {RunOutcome::kFailed, e.what(), 0};
  }
  ReleaseClaim(paths.claim);
  return finished;
}

}  // namespace dst::sweep
