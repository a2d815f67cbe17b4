// dst run RUN.yaml [-o DIR] [--set k=v ...] and dst show RUN.h5 [--json] [--blocking].
#include <pwd.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "run_in_progress.hpp"
#include "show_blocking.hpp"
#include "dst/engine/end_state.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/engine/simulation.hpp"
#include "dst/sweep/files.hpp"
#include "dst/sweep/record.hpp"
#include "dst/sweep/run_file.hpp"
#include "dst/version.hpp"

namespace dst::app {

namespace {

std::atomic<bool> g_stop{false};
extern "C" void HandleStopSignal(int) { g_stop.store(true); }

// The summary as one flat JSON object (schema dst.run_summary): what `dst show
// --json` prints and what `dst run` leaves in DIR/summary.json for the sweep.
nlohmann::json SummaryJson(const RunSummary& s, const Provenance& p) {
  nlohmann::json j;
  j["schema"] = "dst.run_summary";
  j["schema_version"] = 1;
  for (const auto& f : kSummaryEstimates) {
    j[f.name] = (s.*f.member).value;
    j[std::string(f.name) + "_err"] = (s.*f.member).err;
    j[std::string(f.name) + "_err_converged"] = (s.*f.member).converged;
  }
  for (const auto& f : kSummaryScalars) j[f.name] = s.*f.member;
  j["transient_detected"] = s.transient_detected;
  if (s.continued_from_strain >= 0) j["continued_from_strain"] = s.continued_from_strain;
  j["samples"] = s.samples;
  j["steps"] = s.steps;
  j["termination"] = ToString(s.termination);
  j["message"] = s.message;
  j["config_hash"] = p.config_hash;
  j["git_describe"] = p.git_describe.empty() ? kGitDescribe : p.git_describe;
  j["seed"] = p.seed;
  return j;
}

std::string HumanDuration(double seconds) {
  if (seconds < 0) return "?";
  if (seconds < 120) return fmt::format("{:.0f}s", seconds);
  if (seconds < 7200) return fmt::format("{:.1f}min", seconds / 60);
  return fmt::format("{:.1f}h", seconds / 3600);
}

// On a terminal one line redrawn in place; in a log, plain lines at most every 30 s.
std::function<void(const Progress&)> MakeProgressPrinter(bool tty) {
  auto last = std::make_shared<std::chrono::steady_clock::time_point>();
  return [tty, last](const Progress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (!tty && now - *last < std::chrono::seconds(30)) return;
    *last = now;
    std::string line;
    if (p.phase == Phase::kCompaction) {
      line = fmt::format("compaction: gap {:.3f} d, step {}, {}", p.strain, p.step,
                         HumanDuration(p.elapsed_seconds));
    } else {
      line = fmt::format("{}: strain {:.3f}/{:.3f}  phi {:.4f}  eta {:.4g}  elapsed {}  ETA {}",
                         ToString(p.phase), p.strain, p.strain_target, p.phi, p.eta,
                         HumanDuration(p.elapsed_seconds), HumanDuration(p.eta_seconds));
    }
    if (tty)
      std::fprintf(stderr, "\r\033[K%s", line.c_str());
    else
      std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
  };
}

void PrintHumanSummary(const RunSummary& s) {
  auto row = [](const char* name, const Estimate& e) {
    fmt::print("  {:<10} {:>12.6g} ± {:.2g}\n", name, e.value, e.err);
  };
  fmt::print("termination: {}{}\n", ToString(s.termination), s.message.empty() ? "" : " — " + s.message);
  row("phi", s.phi);
  row("eta/eta0", s.eta);
  row("mu", s.mu);
  row("chi_f", s.chi_f);
  row("z", s.z);
  row("pressure", s.pressure);
  fmt::print("  J = {:.4g}, f_cl/(P d) = {:.4g}, strain {:.3g} (transient {:.3g}{}), {} samples, {} steps, {:.1f} s\n",
             s.J, s.fcl_pd, s.strain, s.transient_strain, s.transient_detected ? ", detected" : "",
             s.samples, s.steps, s.wall_seconds);
}

std::string JoinCommandLine() {
  std::string out;
  for (const auto& a : command_line()) {
    if (!out.empty()) out += ' ';
    out += a;
  }
  return out;
}

// A line of a command's standard output, without its newline ("" if it fails).
std::string FirstLineOf(const char* command) {
  FILE* pipe = popen(command, "r");
  if (!pipe) return "";
  char buffer[512] = {};
  const bool got = std::fgets(buffer, sizeof buffer, pipe) != nullptr;
  const int status = pclose(pipe);
  if (!got || status != 0) return "";
  std::string line = buffer;
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  return line;
}

// Who answers for the run (/h5md/author): DST_AUTHOR, else git's user.name, else
// the login name. Resolved here, not in the engine (which reads no environment),
// and kept out of the configuration, whose hash names the run.
std::string ResolveAuthor() {
  if (const char* set = std::getenv("DST_AUTHOR"); set && *set) return set;
  if (std::string git = FirstLineOf("git config user.name 2>/dev/null"); !git.empty()) return git;
  if (const char* user = std::getenv("USER"); user && *user) return user;
  if (const passwd* pw = getpwuid(geteuid()); pw && pw->pw_name) return pw->pw_name;
  return "";
}

struct RunArgs {
  std::string file;
  std::string out_dir;
  std::vector<std::string> sets;
  bool no_resume = false;
  bool quiet = false;
  std::string continue_from;  // a finished run's folder (run.yaml + run.h5)
};

// --continue-from DIR: the finished run in DIR (its run.yaml and run.h5) that this
// one may go on from (ContinuationProblem), or a message naming what is wrong.
std::optional<Continuation> LoadContinuation(const std::string& dir, const RunConfig& config, std::string* why) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::is_directory(dir) ? fs::path(dir) : fs::path(dir).parent_path();
  const std::string run_file = (folder / "run.h5").string(), run_yaml = (folder / "run.yaml").string();
  std::string problem;
  // A folder that kept only its end state (a fresh clone, a purged scratch) can
  // warm-start a run but not be continued: that needs the samples, blocking sums
  // and snapshots of run.h5.
  if (const std::string end_state = (folder / kEndStateFileName).string();
      !fs::exists(run_file) && fs::exists(end_state)) {
    *why = fmt::format("--continue-from {}: {} has no run.h5, only {}: going on from a run needs its full run.h5 "
                       "(samples, blocking sums, counters); an end state can only warm-start a new run "
                       "(initial.from: {})",
                       dir, folder.string(), kEndStateFileName, end_state);
    return std::nullopt;
  }
  if (!IsRunFile(run_file, &problem)) {
    *why = fmt::format("--continue-from {}: {}", dir, problem);
    return std::nullopt;
  }
  sweep::ResolvedRun source;
  try {
    source = sweep::LoadRunFile(run_yaml);
  } catch (const sweep::ConfigError& e) {
    *why = fmt::format("--continue-from {}: {}", dir, e.what());
    return std::nullopt;
  }
  // A sweep's run folder says its physics version; a run of another version is
  // other physics, whatever its configuration (run.h5 does not record the version).
  if (const auto record = sweep::ReadFileText((folder / "record.json").string())) {
    const nlohmann::json r = nlohmann::json::parse(*record, nullptr, false);
    if (r.is_object() && r.value("physics_version", kPhysicsVersion) != kPhysicsVersion) {
      *why = fmt::format("--continue-from {}: its record.json is of physics version {}, this dst is version {}", dir,
                         r.value("physics_version", 0), kPhysicsVersion);
      return std::nullopt;
    }
  }
  if (std::string p = ContinuationProblem(source.config, config); !p.empty()) {
    *why = fmt::format("--continue-from {}: {}", dir, p);
    return std::nullopt;
  }
  return Continuation{run_file, source.config, source.config_hash()};
}

int RunCommand(const RunArgs& args) {
  sweep::ResolvedRun resolved;
  try {
    resolved = sweep::LoadRunFile(args.file, args.sets);
  } catch (const sweep::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitBadInput;
  }
  if (!resolved.config.initial.from.empty()) {
    std::string why;
    if (!HoldsEndState(resolved.config.initial.from, &why)) {
      std::fprintf(stderr, "%s: initial.from: %s\n", args.file.c_str(), why.c_str());
      return kExitBadInput;
    }
  }
  const std::string out_dir = args.out_dir.empty()
                                  ? (std::filesystem::path(args.file).parent_path() /
                                     std::filesystem::path(args.file).stem())
                                        .string()
                                  : args.out_dir;
  Provenance prov;
  prov.resolved_yaml = resolved.resolved_yaml;
  prov.config_hash = resolved.config_hash();
  prov.command_line = JoinCommandLine();
  prov.git_describe = kGitDescribe;
  prov.author = ResolveAuthor();
  prov.seed = resolved.config.system.seed;

  RunOptions opt;
  opt.output_dir = out_dir;
  opt.resume = !args.no_resume;
  if (!args.continue_from.empty()) {
    std::string why;
    opt.continue_from = LoadContinuation(args.continue_from, resolved.config, &why);
    if (!opt.continue_from) {
      std::fprintf(stderr, "%s: %s\n", args.file.c_str(), why.c_str());
      return kExitBadInput;
    }
  }
  opt.stop_requested = &g_stop;
  if (!args.quiet) opt.on_progress = MakeProgressPrinter(isatty(STDERR_FILENO));
  std::signal(SIGINT, HandleStopSignal);
  std::signal(SIGTERM, HandleStopSignal);
  // A closed terminal checkpoints and stops like SIGTERM, unless nohup ignores it.
  if (std::signal(SIGHUP, HandleStopSignal) == SIG_IGN) std::signal(SIGHUP, SIG_IGN);

  RunSummary summary;
  try {
    summary = RunSimulation(resolved.config, prov, opt);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "\n%s: %s\n", args.file.c_str(), e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\ndst run: %s\n", e.what());
    return kExitFailure;
  }
  if (opt.on_progress && isatty(STDERR_FILENO)) std::fprintf(stderr, "\n");
  try {
    nlohmann::json summary_json = SummaryJson(summary, prov);
    // The folder this run went on from (in a sweep: the source run's id).
    if (summary.continued_from_strain >= 0)
      summary_json["continued_from"] =
          std::filesystem::path(opt.continue_from->run_file).parent_path().filename().string();
    // A run that ended at run.strain short of its error target is usable but
    // says so, here and in the record (dst status shows it).
    if (std::string warning = sweep::TargetErrorWarning(summary_json, resolved.config.run.target_rel_error);
        !warning.empty()) {
      summary_json["warnings"] = nlohmann::json::array({warning});
      std::fprintf(stderr, "dst run: warning: %s\n", warning.c_str());
    }
    sweep::WriteFileAtomically((std::filesystem::path(out_dir) / "summary.json").string(),
                               summary_json.dump(2) + "\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dst run: %s\n", e.what());
    return kExitFailure;
  }
  PrintHumanSummary(summary);
  switch (summary.termination) {
    case Termination::kCompleted:
    case Termination::kTargetErrorReached:
      fmt::print("wrote {}\n", (std::filesystem::path(out_dir) / "run.h5").string());
      return kExitOk;
    case Termination::kInterrupted: return 3;
    case Termination::kBlowUp:
    case Termination::kNoMeasurement:
      std::fprintf(stderr, "dst run: the run failed: %s\n", summary.message.c_str());
      return kExitFailure;
  }
  return kExitFailure;
}

int ShowCommand(const std::string& path, bool json) {
  try {
    Provenance prov;
    RunSummary s;
    const bool in_progress = !RunFileHasSummary(path);
    if (in_progress) {
      // A checkpoint: what the run would report if it ended there.
      const RunArchive run = ReadRunWithSummary(path);
      s = run.summary;
      prov = run.provenance;
    } else {
      s = ReadRunSummary(path, &prov);
    }
    if (json) {
      nlohmann::json j = SummaryJson(s, prov);
      if (in_progress) j["in_progress"] = true;
      fmt::print("{}\n", j.dump());
    } else {
      if (in_progress)
        fmt::print("{}: a run in progress (a checkpoint); its summary if it ended here, errors from the samples so "
                   "far:\n",
                   path);
      PrintHumanSummary(s);
      fmt::print("config hash {}, {}, seed {}\n", prov.config_hash, prov.git_describe, prov.seed);
    }
    return kExitOk;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dst show: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace

void register_run_commands(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();
  auto* run = app.add_subcommand("run", "Run one simulation from a run file");
  run->add_option("file", args->file, "run file (YAML)")->required();
  run->add_option("-o,--output", args->out_dir, "output folder (default: next to the run file, named after it)");
  run->add_option("--set", args->sets, "override a key, e.g. --set control.J=1e-3 (repeatable)");
  run->add_flag("--no-resume", args->no_resume, "ignore an existing checkpoint.h5 (it is overwritten)");
  run->add_option("--continue-from", args->continue_from,
                  "without a checkpoint.h5: go on from the finished run in this folder (run.yaml + run.h5; "
                  "an end_state.h5 alone is not enough), "
                  "whose config differs only in run.strain / run.max_time, instead of starting fresh; the result "
                  "has a straight run's bits (else it starts fresh and says why)");
  run->add_flag("-q,--quiet", args->quiet, "no progress output");
  run->callback([args] { exit_code() = RunCommand(*args); });

  auto show_file = std::make_shared<std::string>();
  auto show_json = std::make_shared<bool>(false);
  auto* show = app.add_subcommand("show", "Print the summary of a run file");
  show->add_option("file", *show_file, "run.h5, or a run's checkpoint.h5 (its summary if it ended there)")->required();
  show->add_flag("--json", *show_json, "one JSON object");
  auto show_blocking = std::make_shared<bool>(false);
  show->add_flag("--blocking", *show_blocking,
                 "the blocking curve behind each error (phi, eta, mu, chi_f, z, pressure): converged or not, and "
                 "how many samples a plateau would need");
  show->callback([show_file, show_json, show_blocking] {
    exit_code() = *show_blocking ? ShowBlockingCommand(*show_file, *show_json) : ShowCommand(*show_file, *show_json);
  });
}

}  // namespace dst::app
