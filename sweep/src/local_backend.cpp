// The local backend: a pool of worker processes on this machine, started
// without a shell, each run's output in its log.txt; warm-started runs wait for
// their source, a failed run never disturbs the others, Ctrl-C stops the runs
// with their checkpoints kept.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "claim.hpp"
#include "dst/sweep/executor.hpp"
#include "dst/sweep/files.hpp"
#include "process.hpp"
#include "dst/sweep/record.hpp"

namespace dst::sweep {

namespace {

using Clock = std::chrono::steady_clock;

volatile sig_atomic_t g_stop_requested = 0;
void RequestStop(int) { g_stop_requested = 1; }

// The last `count` lines of a log, to show beside a failure.
std::string LastLines(const std::string& path, int count) {
  std::string text = ReadFileText(path).value_or("");
  std::vector<std::string> lines;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    lines.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  std::string out;
  for (std::size_t i = lines.size() > std::size_t(count) ? lines.size() - count : 0; i < lines.size(); ++i) {
    out += "    " + lines[i] + "\n";
  }
  return out;
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  long s = std::lround(seconds);
  if (s >= 3600) return fmt::format("{}h{:02}m", s / 3600, (s % 3600) / 60);
  if (s >= 60) return fmt::format("{}m{:02}s", s / 60, s % 60);
  return fmt::format("{}s", s);
}

class LocalPool {
 public:
  LocalPool(const std::vector<RunTask>& tasks, const LocalOptions& options) : tasks_(tasks), options_(options) {
    runner_ = options.runner.empty() ? DefaultRunner() : options.runner;
    jobs_ = options.jobs > 0 ? options.jobs : std::max(1u, std::thread::hardware_concurrency());
    for (std::size_t i = 0; i < tasks_.size(); ++i) {
      pending_.insert(i);
      in_plan_.insert(tasks_[i].run.id);
    }
  }

  ExecutionReport Run() {
    struct sigaction action {};
    action.sa_handler = RequestStop;
    sigemptyset(&action.sa_mask);
    struct sigaction old_int {}, old_term {};
    sigaction(SIGINT, &action, &old_int);
    sigaction(SIGTERM, &action, &old_term);
    // A closed terminal (SIGHUP) stops the sweep like SIGTERM: engines stopped,
    // claims released. Under nohup SIGHUP is ignored, and stays so.
    struct sigaction old_hup {};
    sigaction(SIGHUP, nullptr, &old_hup);
    const bool hup_ignored = old_hup.sa_handler == SIG_IGN;
    if (!hup_ignored) sigaction(SIGHUP, &action, nullptr);
    g_stop_requested = 0;
    while (!pending_.empty() || !running_.empty() || !waiting_.empty()) {
      if (g_stop_requested) {
        StopAll();
        break;
      }
      StartReady();
      bool progressed = ReapFinished();
      progressed = CheckWaiting() || progressed;
      if (running_.empty() && waiting_.empty() && !pending_.empty() && !AnyStartable()) {
        // Only tasks whose dependency failed (or stop-after-failure) remain.
        report_.skipped += static_cast<int>(pending_.size());
        pending_.clear();
      }
      if (!progressed) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    if (!hup_ignored) sigaction(SIGHUP, &old_hup, nullptr);
    return report_;
  }

 private:
  struct Running {
    std::size_t task;
    Clock::time_point started;
  };

  bool DependencyDone(const RunTask& t) const {
    const std::string& dep = t.run.warm_start_from_id;
    return dep.empty() || done_ids_.count(dep) || !in_plan_.count(dep);
  }
  bool DependencyFailed(const RunTask& t) const { return failed_ids_.count(t.run.warm_start_from_id) > 0; }

  bool AnyStartable() const {
    if (stop_starting_) return false;
    for (std::size_t i : pending_) {
      if (DependencyDone(tasks_[i])) return true;
    }
    return false;
  }

  void StartReady() {
    for (auto it = pending_.begin(); it != pending_.end() && static_cast<int>(running_.size()) < jobs_ && !stop_starting_;) {
      const RunTask& task = tasks_[*it];
      if (DependencyFailed(task)) {
        Print(fmt::format("skip {} ({} {}): its warm-start source failed", task.run.id, task.run.family, task.run.label));
        failed_ids_.insert(task.run.id);
        ++report_.skipped;
        it = pending_.erase(it);
        continue;
      }
      if (!DependencyDone(task)) {
        ++it;
        continue;
      }
      Start(*it);
      it = pending_.erase(it);
    }
  }

  void Start(std::size_t index) {
    const RunTask& task = tasks_[index];
    const RunPaths paths = PathsFor(options_.results_dir, task.run.id);
    bool claimed = false;
    try {
      claimed = TryClaim(paths.claim);
    } catch (const std::exception& e) {
      // The claim could not be written (a full disk): nothing of the run was touched.
      RecordFailure(index, e.what());
      return;
    }
    if (!claimed) {
      Print(fmt::format("wait {} ({} {}): {} is running it", task.run.id, task.run.family, task.run.label,
                        ReadClaimHolder(paths.claim)));
      waiting_.insert(index);
      return;
    }
    // Another dst make may have finished it between our plan and our claim (a
    // forced run is done already: it runs anyway).
    if (!task.forced && InspectRun(options_.results_dir, task.run.id).state == RunState::kDone) {
      ReleaseClaim(paths.claim);
      done_ids_.insert(task.run.id);
      ++report_.done;
      Print(fmt::format("done {} ({} {}) by another dst make", task.run.id, task.run.family, task.run.label));
      return;
    }
    try {
      std::vector<std::string> argv = PrepareRun(options_.results_dir, task, runner_);
      pid_t pid = SpawnLogged(argv, paths.log);
      RecordClaimWorker(paths.claim, pid);
      running_[pid] = {index, Clock::now()};
    } catch (const std::exception& e) {
      try {
        WriteFileAtomically(paths.failed, nlohmann::json({{"exit_code", -1}, {"reason", e.what()}}).dump(2) + "\n");
      } catch (const std::exception&) {
        // a full disk or a broken run folder: the failure is still reported below
      }
      ReleaseClaim(paths.claim);
      RecordFailure(index, e.what());
    }
  }

  bool ReapFinished() {
    bool any = false;
    for (auto it = running_.begin(); it != running_.end();) {
      int status = 0;
      pid_t r = ::waitpid(it->first, &status, WNOHANG);
      if (r == 0 || (r < 0 && errno == EINTR)) {
        ++it;
        continue;
      }
      any = true;
      const std::size_t index = it->second.task;
      const double seconds = std::chrono::duration<double>(Clock::now() - it->second.started).count();
      const int code = r < 0 ? 127 : ExitCodeOf(status);
      it = running_.erase(it);
      FinishedRun finished = FinishRun(options_.results_dir, tasks_[index], code, seconds, runner_);
      ReleaseClaim(PathsFor(options_.results_dir, tasks_[index].run.id).claim);
      worker_seconds_ += seconds;
      ++finished_count_;
      switch (finished.outcome) {
        case RunOutcome::kDone:
          done_ids_.insert(tasks_[index].run.id);
          ++report_.done;
          Print(fmt::format("done {} ({} {}) in {}", tasks_[index].run.id, tasks_[index].run.family,
                            tasks_[index].run.label, FormatDuration(seconds)));
          break;
        case RunOutcome::kInterrupted:
          report_.interrupted = true;
          Print(fmt::format("interrupted {} ({} {})", tasks_[index].run.id, tasks_[index].run.family,
                            tasks_[index].run.label));
          break;
        default: RecordFailure(index, finished.reason); break;
      }
    }
    return any;
  }

  bool CheckWaiting() {
    bool any = false;
    for (auto it = waiting_.begin(); it != waiting_.end();) {
      const RunTask& task = tasks_[*it];
      const RunPaths paths = PathsFor(options_.results_dir, task.run.id);
      if (ClaimHolderAlive(paths.claim)) {
        ++it;
        continue;
      }
      any = true;
      RunStatus status = InspectRun(options_.results_dir, task.run.id);
      if (status.state == RunState::kDone) {
        done_ids_.insert(task.run.id);
        ++report_.done;
        Print(fmt::format("done {} ({} {}) by another dst make", task.run.id, task.run.family, task.run.label));
      } else if (status.state == RunState::kFailed) {
        RecordFailure(*it, "it failed in another dst make: " + status.reason);
      } else {
        // The other make stopped without finishing it (interrupted, killed): run it here.
        pending_.insert(*it);
      }
      it = waiting_.erase(it);
    }
    return any;
  }

  void RecordFailure(std::size_t index, const std::string& reason) {
    const RunTask& task = tasks_[index];
    failed_ids_.insert(task.run.id);
    report_.failed_ids.push_back(task.run.id);
    ++report_.failed;
    const RunPaths paths = PathsFor(options_.results_dir, task.run.id);
    Print(fmt::format("FAILED {} ({} {}): {}\n  log: {}\n{}", task.run.id, task.run.family, task.run.label, reason,
                      paths.log, LastLines(paths.log, 5)));
    if (!options_.keep_going) stop_starting_ = true;
  }

  void StopAll() {
    Print(fmt::format("stopping: sending SIGTERM to {} run(s); they keep their checkpoints", running_.size()));
    for (auto& [pid, r] : running_) ::kill(pid, SIGTERM);
    for (auto& [pid, r] : running_) {
      int status = 0;
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      FinishRun(options_.results_dir, tasks_[r.task], ExitCodeOf(status), 0, runner_);
      ReleaseClaim(PathsFor(options_.results_dir, tasks_[r.task].run.id).claim);
    }
    running_.clear();
    report_.interrupted = true;
  }

  void Print(const std::string& event) {
    const std::size_t total = tasks_.size();
    const std::size_t remaining = pending_.size() + running_.size() + waiting_.size();
    const double per_run = finished_count_ > 0 ? worker_seconds_ / finished_count_ : NAN;
    const double eta = per_run * static_cast<double>(remaining) / jobs_;
    fmt::print("[{}/{} done, {} failed, {} running, ETA {}] {}\n", report_.done, total, report_.failed,
               running_.size(), remaining == 0 ? "0s" : FormatDuration(eta), event);
    std::fflush(stdout);
  }

  const std::vector<RunTask>& tasks_;
  LocalOptions options_;
  std::string runner_;
  int jobs_ = 1;
  std::set<std::size_t> pending_;
  std::set<std::size_t> waiting_;
  std::map<pid_t, Running> running_;
  std::set<std::string> in_plan_, done_ids_, failed_ids_;
  bool stop_starting_ = false;
  ExecutionReport report_;
  double worker_seconds_ = 0;
  int finished_count_ = 0;
};

}  // namespace

ExecutionReport ExecuteLocally(const std::vector<RunTask>& tasks, const LocalOptions& options) {
  return LocalPool(tasks, options).Run();
}

}  // namespace dst::sweep
