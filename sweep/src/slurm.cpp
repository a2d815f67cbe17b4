// The Slurm backend. `dst make --backend slurm` packs the runs to do into one job
// array (warm-start chains stay inside one task, in order), writes a manifest
// from task id to runs, and submits it; each array task runs
// `dst sweep-task MANIFEST ID`, which claims, runs and records its runs exactly
// as the local backend does. Nothing from YAML reaches a shell: sbatch gets an
// argv, and the job script holds only single-quoted paths.
#include "dst/sweep/slurm.hpp"

#include <signal.h>

#include <csignal>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dst/sweep/files.hpp"
#include "identity.hpp"
#include "process.hpp"
#include "dst/sweep/record.hpp"
#include "dst/sweep/run_file.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kManifestSchema = "dst.slurm_manifest";
constexpr int kManifestSchemaVersion = 1;

std::string ShellSingleQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string SubmissionsDir(const std::string& results_dir) { return (fs::path(results_dir) / "slurm").string(); }
std::string LatestPointer(const std::string& results_dir, const std::string& workflow) {
  return (fs::path(SubmissionsDir(results_dir)) / (workflow + ".latest")).string();
}

}  // namespace

std::vector<std::vector<const RunTask*>> PackSlurmTasks(const std::vector<RunTask>& tasks, int runs_per_task) {
  std::map<std::string, const RunTask*> by_id;
  for (const RunTask& t : tasks) by_id[t.run.id] = &t;
  std::map<std::string, std::vector<const RunTask*>> children;
  std::vector<const RunTask*> roots;
  for (const RunTask& t : tasks) {
    if (!t.run.warm_start_from_id.empty() && by_id.count(t.run.warm_start_from_id)) {
      children[t.run.warm_start_from_id].push_back(&t);
    } else {
      roots.push_back(&t);
    }
  }
  std::vector<std::vector<const RunTask*>> units;
  for (const RunTask* root : roots) {
    std::vector<const RunTask*> unit;
    std::vector<const RunTask*> stack{root};
    while (!stack.empty()) {
      const RunTask* t = stack.back();
      stack.pop_back();
      unit.push_back(t);
      for (const RunTask* c : children[t->run.id]) stack.push_back(c);
    }
    units.push_back(unit);
  }
  std::vector<std::vector<const RunTask*>> packed;
  for (auto& unit : units) {
    if (packed.empty() || static_cast<int>(packed.back().size() + unit.size()) > runs_per_task) packed.emplace_back();
    packed.back().insert(packed.back().end(), unit.begin(), unit.end());
  }
  return packed;
}

namespace {

json TaskEntry(const RunTask& t) {
  json entry = {{"id", t.run.id},         {"family", t.run.family},     {"families", t.families},
                {"label", t.run.label},   {"reason", t.reason},         {"warm_start_from", t.run.warm_start_from_id},
                {"resolved_yaml", t.run.resolved.resolved_yaml}};
  if (t.forced) entry["forced"] = true;  // only when set: manifests of unforced runs keep their shape
  if (t.in_warm_start_family) entry["in_warm_start_family"] = true;  // keeps its end state (FinishRun)
  return entry;
}

int MaxArraySize() {
  std::string text;
  try {
    if (RunCapture({"scontrol", "show", "config"}, &text) != 0) return 1001;
  } catch (const std::exception&) {
    return 1001;
  }
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("MaxArraySize", 0) == 0) {
      auto eq = line.find('=');
      if (eq != std::string::npos) return std::atoi(line.c_str() + eq + 1);
    }
  }
  return 1001;
}

// Job ids of our submissions that squeue still lists (pending or running).
std::set<std::string> ActiveArrayTaskIds(const std::string& job_id) {
  std::set<std::string> active;
  std::string text;
  try {
    if (RunCapture({"squeue", "-h", "-r", "-j", job_id, "-o", "%i %T"}, &text) != 0) return active;
  } catch (const std::exception&) {
    return active;
  }
  std::istringstream in(text);
  std::string id, state;
  while (in >> id >> state) active.insert(id + " " + state);
  return active;
}

std::map<int, std::string> TaskStates(const std::string& job_id) {
  std::map<int, std::string> states;
  for (const std::string& entry : ActiveArrayTaskIds(job_id)) {
    std::string id = entry.substr(0, entry.find(' '));
    std::string state = entry.substr(entry.find(' ') + 1);
    auto underscore = id.find('_');
    if (underscore == std::string::npos) continue;
    std::string tasks = id.substr(underscore + 1);
    if (!tasks.empty() && tasks.front() == '[') {
      // A pending remainder "[3-7%2]": expand the range.
      int first = 0, last = 0;
      if (std::sscanf(tasks.c_str(), "[%d-%d", &first, &last) == 2) {
        for (int t = first; t <= last; ++t) states[t] = state;
      } else if (std::sscanf(tasks.c_str(), "[%d", &first) == 1) {
        states[first] = state;
      }
    } else {
      states[std::atoi(tasks.c_str())] = state;
    }
  }
  return states;
}

// Final states from accounting, where the cluster keeps it ("JOB_TASK|STATE").
std::map<int, std::string> AccountedStates(const std::string& job_id) {
  std::map<int, std::string> states;
  std::string text;
  try {
    if (RunCapture({"sacct", "-n", "-X", "-P", "-j", job_id, "-o", "JobID,State"}, &text) != 0) return states;
  } catch (const std::exception&) {
    return states;
  }
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    auto underscore = line.find('_');
    auto bar = line.find('|');
    if (underscore == std::string::npos || bar == std::string::npos || bar < underscore) continue;
    std::string task = line.substr(underscore + 1, bar - underscore - 1);
    if (task.empty() || task.front() == '[') continue;
    std::string state = line.substr(bar + 1);
    states[std::atoi(task.c_str())] = state.substr(0, state.find(' '));  // "CANCELLED by 0" -> CANCELLED
  }
  return states;
}

std::optional<json> LatestSubmission(const std::string& results_dir, const std::string& workflow) {
  auto dir = ReadFileText(LatestPointer(results_dir, workflow));
  if (!dir) return std::nullopt;
  std::string path = (fs::path(*dir) / "manifest.json").string();
  json manifest = json::parse(ReadFileText(path).value_or("null"), nullptr, false);
  if (!manifest.is_object()) return std::nullopt;
  return manifest;
}

}  // namespace

int SubmitToSlurm(const std::string& results_dir, const Workflow& workflow, const std::vector<RunTask>& all_tasks,
                  const SlurmOptions& options, const std::string& runner) {
  // Runs still queued or running in an earlier submission are not submitted again.
  std::set<std::string> in_flight;
  if (auto previous = LatestSubmission(results_dir, workflow.name)) {
    std::map<int, std::string> states = TaskStates((*previous)["job_id"].get<std::string>());
    for (auto& [task, state] : states) {
      if (task < static_cast<int>((*previous)["tasks"].size())) {
        for (const json& run : (*previous)["tasks"][task]) in_flight.insert(run["id"].get<std::string>());
      }
    }
  }
  std::vector<RunTask> tasks;
  for (const RunTask& t : all_tasks) {
    if (!in_flight.count(t.run.id)) tasks.push_back(t);
  }
  if (tasks.empty()) {
    fmt::print("every run to do is already queued or running in job {}; follow it with dst status\n",
               LatestSubmission(results_dir, workflow.name).value()["job_id"].get<std::string>());
    return 0;
  }
  const auto packed = PackSlurmTasks(tasks, std::max(1, options.runs_per_task));
  const int max_array = MaxArraySize();
  if (static_cast<int>(packed.size()) > max_array - 1) {
    fmt::print(stderr, "dst make: {} array tasks exceed the cluster's MaxArraySize {}; raise --runs-per-task\n",
               packed.size(), max_array);
    return 2;
  }
  std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", std::gmtime(&now));
  const fs::path dir = fs::absolute(fs::path(SubmissionsDir(results_dir)) / fmt::format("{}-{}", workflow.name, stamp));
  fs::create_directories(dir);
  json manifest;
  manifest["schema"] = kManifestSchema;
  manifest["schema_version"] = kManifestSchemaVersion;
  manifest["workflow"] = workflow.name;
  manifest["results_dir"] = fs::absolute(results_dir).string();
  manifest["runner"] = runner;
  manifest["tasks"] = json::array();
  for (const auto& task : packed) {
    json entries = json::array();
    for (const RunTask* t : task) entries.push_back(TaskEntry(*t));
    manifest["tasks"].push_back(entries);
  }
  const std::string manifest_path = (dir / "manifest.json").string();
  WriteFileAtomically(manifest_path, manifest.dump(2) + "\n");
  const std::string script_path = (dir / "job.sh").string();
  WriteFileAtomically(script_path, fmt::format("#!/bin/bash\n# dst make --backend slurm: one array task runs its runs\n"
                                               "exec {} sweep-task {} \"$SLURM_ARRAY_TASK_ID\"\n",
                                               ShellSingleQuote(SelfExecutable()), ShellSingleQuote(manifest_path)));
  fs::permissions(script_path, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);

  std::vector<std::string> sbatch = {"sbatch",
                                     "--parsable",
                                     fmt::format("--array=0-{}%{}", packed.size() - 1, std::max(1, options.max_parallel)),
                                     "--job-name=dst-" + workflow.name,
                                     "--output=" + (dir / "task-%a.out").string(),
                                     "--time=" + options.time,
                                     "--mem=" + options.memory,
                                     "--cpus-per-task=1",
                                     "--chdir=" + fs::current_path().string()};
  if (!options.partition.empty()) sbatch.push_back("--partition=" + options.partition);
  if (!options.account.empty()) sbatch.push_back("--account=" + options.account);
  sbatch.push_back(script_path);
  std::string out;
  int code = 127;
  try {
    code = RunCapture(sbatch, &out);
  } catch (const std::exception& e) {
    fmt::print(stderr, "dst make: cannot run sbatch: {}\n", e.what());
    return 1;
  }
  std::string job_id = out.substr(0, out.find_first_of(";\n"));
  if (code != 0 || job_id.empty()) {
    fmt::print(stderr, "dst make: sbatch failed (exit {}): {}\n", code, out);
    return 1;
  }
  manifest["job_id"] = job_id;
  manifest["sbatch"] = sbatch;
  WriteFileAtomically(manifest_path, manifest.dump(2) + "\n");
  WriteFileAtomically(LatestPointer(results_dir, workflow.name), dir.string());
  fmt::print("submitted job array {} ({} task(s), {} run(s), up to {} at once); manifest {}\n"
             "follow it with: dst status {} --results {}\n",
             job_id, packed.size(), tasks.size(), options.max_parallel, manifest_path, workflow.file, results_dir);
  return 0;
}

namespace {
// scancel and the time limit send SIGTERM to every process of the task. The engine
// checkpoints and exits 3 on its own; the task only has to outlive it, so that
// ExecuteOne releases the run's claim (a claim left behind names this host, and a
// resubmitted task on another node would take the run for still running).
volatile std::sig_atomic_t g_task_stop = 0;
extern "C" void OnTaskStopSignal(int) { g_task_stop = 1; }

void InstallTaskStopHandlers() {
  struct sigaction action {};
  action.sa_handler = OnTaskStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: waitpid returns EINTR and ExecuteOne waits again
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
}
}  // namespace

int RunSlurmTask(const std::string& manifest_path, int task_id) {
  InstallTaskStopHandlers();
  if (task_id < 0) {
    const char* env = std::getenv("SLURM_ARRAY_TASK_ID");
    if (!env) {
      fmt::print(stderr, "dst sweep-task: no task id and no SLURM_ARRAY_TASK_ID\n");
      return 2;
    }
    task_id = std::atoi(env);
  }
  json manifest = json::parse(ReadFileText(manifest_path).value_or("null"), nullptr, false);
  if (!manifest.is_object() || manifest.value("schema", "") != kManifestSchema ||
      manifest.value("schema_version", 0) != kManifestSchemaVersion) {
    fmt::print(stderr, "dst sweep-task: {} is not a dst slurm manifest\n", manifest_path);
    return 2;
  }
  if (task_id >= static_cast<int>(manifest["tasks"].size())) {
    fmt::print(stderr, "dst sweep-task: no task {} in {}\n", task_id, manifest_path);
    return 2;
  }
  const std::string results_dir = manifest["results_dir"];
  const std::string runner = manifest["runner"];
  std::set<std::string> failed;
  for (const json& entry : manifest["tasks"][task_id]) {
    if (g_task_stop) {
      fmt::print("run {}: not started, the task was stopped (scancel or time limit)\n",
                 entry["id"].get<std::string>());
      failed.insert(entry["id"].get<std::string>());
      continue;
    }
    RunTask task;
    task.run.id = entry["id"];
    task.run.family = entry["family"];
    task.run.label = entry["label"];
    task.run.warm_start_from_id = entry["warm_start_from"];
    task.families = entry["families"].get<std::vector<std::string>>();
    task.reason = entry["reason"];
    task.forced = entry.value("forced", false);
    task.in_warm_start_family = entry.value("in_warm_start_family", false);
    task.run.resolved = ResolveRunNode(YAML::Load(entry["resolved_yaml"].get<std::string>()), manifest_path);
    if (RunId(task.run.resolved.config, task.run.warm_start_from_id) != task.run.id) {
      fmt::print("run {}: its resolved config no longer gives this id (another physics version?); skipped\n",
                 task.run.id);
      failed.insert(task.run.id);
      continue;
    }
    if (failed.count(task.run.warm_start_from_id)) {
      fmt::print("run {} ({}): skipped, its warm-start source failed\n", task.run.id, task.run.label);
      failed.insert(task.run.id);
      continue;
    }
    FinishedRun finished = ExecuteOne(results_dir, task, runner);
    const char* word = finished.outcome == RunOutcome::kDone               ? "done"
                       : finished.outcome == RunOutcome::kClaimedElsewhere ? "claimed elsewhere"
                       : finished.outcome == RunOutcome::kInterrupted      ? "interrupted"
                                                                           : "FAILED";
    fmt::print("run {} ({} {}): {} {}\n", task.run.id, task.run.family, task.run.label, word, finished.reason);
    std::fflush(stdout);
    if (finished.outcome != RunOutcome::kDone) failed.insert(task.run.id);
  }
  return failed.empty() ? 0 : 1;
}

void PrintSlurmStatus(const std::string& results_dir, const Workflow& workflow) {
  auto manifest = LatestSubmission(results_dir, workflow.name);
  if (!manifest || !manifest->contains("job_id")) return;
  const std::string job_id = (*manifest)["job_id"];
  std::map<int, std::string> queued = TaskStates(job_id);
  std::map<int, std::string> accounted = AccountedStates(job_id);
  std::map<std::string, int> counts;
  std::vector<int> failed_tasks;
  const json& tasks = (*manifest)["tasks"];
  for (int t = 0; t < static_cast<int>(tasks.size()); ++t) {
    if (queued.count(t)) {
      ++counts[queued[t]];
      continue;
    }
    // Gone from the queue: sacct says how it ended where accounting is kept;
    // the runs' records decide otherwise (and overrule a COMPLETED whose runs
    // did not all finish).
    bool all_done = true;
    for (const json& run : tasks[t]) all_done = all_done && InspectRun(results_dir, run["id"]).state == RunState::kDone;
    std::string state = all_done ? "COMPLETED" : "FAILED";
    if (accounted.count(t) && !(accounted[t] == "COMPLETED" && !all_done)) state = accounted[t];
    ++counts[state];
    if (state != "COMPLETED") failed_tasks.push_back(t);
  }
  std::vector<std::string> parts;
  for (auto& [state, n] : counts) parts.push_back(fmt::format("{} {}", n, state));
  fmt::print("slurm job {}: {} task(s): {}\n", job_id, tasks.size(), fmt::join(parts, ", "));
  if (!failed_tasks.empty()) {
    fmt::print("  failed task(s) {}; logs in {}/task-N.out; `dst make {} --backend slurm` resubmits only their runs\n",
               fmt::join(failed_tasks, ","), fs::path(ReadFileText(LatestPointer(results_dir, workflow.name)).value_or("")).string(),
               workflow.file);
  }
}

}  // namespace dst::sweep
