// dst bench [--json] [--sizes 256,948,...] [--repeats R] [--threads T]
// Times the hot loop on the reference scene (docs/performance.md): ns per particle
// per step, steps and seconds per unit strain, for several system sizes.
// dst bench --plan N: times planning instead (expanding a two-axis grid family of
// about N runs, as `dst check` and `dst make -n` do), with the peak memory.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/engine/step_benchmark.hpp"
#include "dst/sweep/family.hpp"
#include "dst/sweep/files.hpp"
#include "dst/version.hpp"

namespace dst::app {

namespace {

struct BenchArgs {
  std::vector<int> sizes{256, 948, 4096, 16384};
  int repeats = 3;
  std::vector<int> threads{1};
  double seconds = 1.0;  // target time of one measurement
  bool json = false;
  std::string work_dir;
  int tile_from = 4096;  // sizes above this (multiples of it) are tiled in x
  bool per_strain = false;  // also: CPU per unit strain, euler against rkc, near jamming
  long plan = 0;            // > 0: time planning a family of about this many runs instead
  std::vector<std::string> disk_orders{"as_prepared"};  // BenchDiskOrder names
  std::string scene_file;   // non-empty: start from this run file's or checkpoint's state
};

BenchDiskOrder DiskOrderNamed(const std::string& name) {
  for (BenchDiskOrder o : {BenchDiskOrder::kAsPrepared, BenchDiskOrder::kShuffled, BenchDiskOrder::kSorted})
    if (name == ToString(o)) return o;
  throw std::logic_error("unchecked --disk-order " + name);  // CLI::IsMember checked it
}

double PeakResidentMegabytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in kB on Linux
}

// Planning must scale linearly in the run count (docs/performance.md): a grid of
// k x k runs (system.seed x control.J), expanded as `dst check` expands it.
int PlanBench(const BenchArgs& a) {
  const long side = std::max(1L, std::lround(std::ceil(std::sqrt(static_cast<double>(a.plan)))));
  std::string seeds, js;
  for (long i = 0; i < side; ++i) {
    seeds += fmt::format("{}{}", i ? ", " : "", i + 1);
    js += fmt::format("{}{:.6g}", i ? ", " : "", 1e-3 * std::pow(100.0, side > 1 ? double(i) / double(side - 1) : 0.0));
  }
  const std::string work = a.work_dir.empty()
                               ? (std::filesystem::temp_directory_path() / "dst-bench-plan").string()
                               : a.work_dir;
  std::filesystem::create_directories(work);
  const std::string path = (std::filesystem::path(work) / "plan_grid.yaml").string();
  sweep::WriteFileAtomically(path, fmt::format("family: plan_grid\nprotocol: grid\nmax_runs: {}\n"
                                               "base:\n  system: {{n: 200, lx: 16}}\n  run: {{strain: 3}}\n"
                                               "values:\n  system.seed: [{}]\n  control.J: [{}]\n",
                                               side * side, seeds, js));
  const double rss_before = PeakResidentMegabytes();
  const auto start = std::chrono::steady_clock::now();
  const sweep::Family family = sweep::LoadFamilyFile(path);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::json out = {{"git_describe", kGitDescribe},
                        {"runs", family.runs.size()},
                        {"seconds", seconds},
                        {"microseconds_per_run", 1e6 * seconds / static_cast<double>(family.runs.size())},
                        {"peak_rss_mb", PeakResidentMegabytes()},
                        {"peak_rss_mb_before", rss_before}};
  if (a.json)
    fmt::print("{}\n", out.dump(2));
  else
    fmt::print("planned {} runs ({} x {} grid) in {:.3f} s ({:.1f} us a run), peak RSS {:.0f} MB\n",
               family.runs.size(), side, side, seconds, 1e6 * seconds / static_cast<double>(family.runs.size()),
               PeakResidentMegabytes());
  return kExitOk;
}

// The rkc stage count the accuracy charts chose near jamming: at J = 1e-3 and 1e-4
// s = 24 leaves no observable outside its tolerance (results/accuracy_rkc/, like the
// run files' default s = 16), and s = 32 does (z under the CLM at 1e-3).
constexpr int kChartedRkcStages = 24;

// CPU per unit strain of explicit Euler and of rkc (the default s = 16 and the
// charted s = 24, damping 2), all at the production dt_factor 0.4, on the 948-disk
// scene at J = 1e-3 and 1e-4, measured in this one run: the ratio is the lever the
// rkc integrator buys.
nlohmann::json PerStrain(const std::string& work, double seconds, bool quiet) {
  nlohmann::json rows = nlohmann::json::array();
  if (!quiet) fmt::print("\n{:>8} {:>9} {:>14} {:>12} {:>10}\n", "J", "integr.", "evals/strain", "s/strain", "speedup");
  for (double J : {1e-3, 1e-4}) {
    RunConfig euler = ReferenceScene(948);
    euler.control.J = J;
    euler.run.dt_factor = 0.4;
    const std::string dir = fmt::format("{}/per_strain_J{:g}", work, J);
    std::filesystem::remove_all(dir);
    const RunArchive scene = PrepareScene(euler, dir);
    RunConfig rkc = euler;
    rkc.run.integrator = Integrator::kRkc;
    RunConfig rkc_charted = rkc;
    rkc_charted.run.rkc_stages = kChartedRkcStages;
    double euler_per_strain = 0.0;
    for (const RunConfig* c : {&euler, &rkc, &rkc_charted}) {
      const StepTiming probe = TimeSteps(*c, scene, 20);
      const long steps = std::max<long>(50, static_cast<long>(seconds / (probe.seconds / 20.0)));
      const StepTiming t = TimeSteps(*c, scene, steps);
      if (c == &euler) euler_per_strain = t.seconds_per_strain;
      const double speedup = euler_per_strain / t.seconds_per_strain;
      rows.push_back({{"J", J},
                      {"n", c->system.n},
                      {"integrator", ToString(c->run.integrator)},
                      {"rkc_stages", c->run.rkc_stages},
                      {"rkc_damping", c->run.rkc_damping},
                      {"dt_factor", c->run.dt_factor},
                      {"steps", steps},
                      {"force_evaluations_per_strain", t.evaluations_per_strain},
                      {"seconds_per_strain", t.seconds_per_strain},
                      {"speedup_over_euler", speedup}});
      if (!quiet)
        fmt::print("{:>8.0e} {:>9} {:>14.4g} {:>12.4g} {:>10.2f}\n", J,
                   c == &euler ? std::string("euler") : fmt::format("rkc s{}", c->run.rkc_stages),
                   t.evaluations_per_strain, t.seconds_per_strain, speedup);
    }
  }
  return rows;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// The scene of n free disks: copies of the saved run state side by side in x
// (nothing when n is not a multiple of its size), else the reference scene,
// prepared, or for large N tiled from the tile_from scene.
std::optional<RunArchive> SceneOfSize(const BenchArgs& a, const std::string& work,
                                      const std::optional<RunArchive>& saved, int n, RunConfig* config,
                                      std::string* prepared) {
  *config = ReferenceScene(n);
  *prepared = "compacted and sheared";
  if (saved) {
    // The reference scene's physics (k_n, J, CLM) drives the run's state, which
    // over a bench's few seconds keeps its structure.
    const int own = saved->state.n_free;
    if (n % own != 0) return std::nullopt;
    *config = ReferenceScene(own);
    config->system.lx = saved->state.lx;
    *prepared = n == own ? fmt::format("the state of {}", a.scene_file)
                         : fmt::format("{} copies of the state of {} side by side in x", n / own, a.scene_file);
    return n == own ? *saved : TileSceneInX(*saved, n / own, config);
  }
  if (a.tile_from > 0 && n > a.tile_from && n % a.tile_from == 0) {
    // Large N: copies of the prepared tile_from scene side by side in x (see TileSceneInX).
    const std::string dir = fmt::format("{}/n{}", work, a.tile_from);
    std::filesystem::remove_all(dir);
    const int copies = n / a.tile_from;
    *prepared = fmt::format("{} copies of the {}-disk scene side by side in x", copies, a.tile_from);
    return TileSceneInX(PrepareScene(ReferenceScene(a.tile_from), dir), copies, config);
  }
  const std::string dir = fmt::format("{}/n{}", work, n);
  std::filesystem::remove_all(dir);
  return PrepareScene(*config, dir);
}

int BenchCommand(const BenchArgs& a) {
  if (a.plan > 0) return PlanBench(a);
  const std::string work = a.work_dir.empty()
                               ? (std::filesystem::temp_directory_path() / "dst-bench").string()
                               : a.work_dir;
  nlohmann::json out;
  out["git_describe"] = kGitDescribe;
  const RunConfig reference = ReferenceScene(948);
  out["scene"] = fmt::format("pressure control, CLM f_cl/(P d) = 0.1, J = 1e-3, k_n/P = 2000, dt_factor {}",
                             reference.run.dt_factor);
  out["dt_factor"] = reference.run.dt_factor;
  out["polydispersity"] = reference.system.polydispersity;
  out["sizes"] = nlohmann::json::array();
  if (!a.json) fmt::print("{:>7} {:>7} {:>12} {:>12} {:>14} {:>10} {:>12} {:>8}\n", "N", "threads", "ns/(p step)",
                          "steps/strain", "s/strain", "pairs/p", "disk order", "|i-j|");
  std::optional<RunArchive> saved;
  if (!a.scene_file.empty()) saved = ReadRunArchive(a.scene_file);
  for (int n : a.sizes) {
    RunConfig scene_config;
    std::string prepared;
    std::optional<RunArchive> scene = SceneOfSize(a, work, saved, n, &scene_config, &prepared);
    if (!scene) continue;
    const RunArchive prepared_scene = std::move(*scene);
    for (const std::string& order_name : a.disk_orders)
    for (int threads : a.threads) {
      const BenchDiskOrder order = DiskOrderNamed(order_name);
      const RunArchive scene = WithDiskOrder(prepared_scene, order);
      // calibrate the step count to about a.seconds per measurement
      StepTiming probe = TimeSteps(scene_config, scene, 200, threads);
      const long steps = std::max<long>(500, static_cast<long>(a.seconds / (probe.seconds / 200.0)));
      std::vector<double> ns;
      StepTiming t;
      for (int r = 0; r < a.repeats; ++r) {
        t = TimeSteps(scene_config, scene, steps, threads);
        ns.push_back(t.ns_per_particle_step);
      }
      const double med = Median(ns);
      const double sec_per_strain = med * 1e-9 * t.particles * t.steps_per_strain;
      nlohmann::json row = {{"n", n},
                            {"particles", t.particles},
                            {"threads", threads},
                            {"steps", steps},
                            {"prepared", prepared},
                            {"disk_order", order_name},
                            {"median_contact_index_distance", MedianContactIndexDistance(scene)},
                            {"repeats", a.repeats},
                            {"ns_per_particle_step", med},
                            {"ns_per_particle_step_all", ns},
                            {"steps_per_strain", t.steps_per_strain},
                            {"seconds_per_strain", sec_per_strain},
                            {"pairs_per_particle", t.pairs_per_particle},
                            {"contacts_per_particle", t.contacts_per_particle},
                            {"list_builds_per_1000_steps", 1000.0 * static_cast<double>(t.list_builds) / static_cast<double>(steps)}};
      out["sizes"].push_back(row);
      if (n == 948 && threads == 1 && order == BenchDiskOrder::kAsPrepared && !saved) {
        out["ns_per_particle_step"] = med;
        out["steps_per_strain"] = t.steps_per_strain;
        out["seconds_per_strain"] = sec_per_strain;
      }
      if (!a.json)
        fmt::print("{:>7} {:>7} {:>12.2f} {:>12.4g} {:>14.3g} {:>10.2f} {:>12} {:>8.0f}\n", n, threads, med,
                   t.steps_per_strain, sec_per_strain, t.pairs_per_particle, order_name,
                   MedianContactIndexDistance(scene));
    }
  }
  if (a.per_strain) {
    out["per_strain"] = PerStrain(work, a.seconds, a.json);
    // euler's seconds per strain over rkc's, measured in this run: at the charted
    // stage count rkc_speedup_per_strain_J1e-3 and _J1e-4, at the run files' default
    // s = 16 the same names with _s16.
    for (const auto& row : out["per_strain"]) {
      if (row["integrator"] != "rkc") continue;
      const long exponent = std::lround(std::log10(row["J"].get<double>()));
      const bool charted = row["rkc_stages"] == kChartedRkcStages;
      const std::string suffix = charted ? "" : fmt::format("_s{}", row["rkc_stages"].get<int>());
      out[fmt::format("rkc_speedup_per_strain_J1e{}{}", exponent, suffix)] = row["speedup_over_euler"];
    }
    out["rkc_charted_stages"] = kChartedRkcStages;
  }
  if (a.json) fmt::print("{}\n", out.dump(2));
  return kExitOk;
}

}  // namespace

void register_bench_commands(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  auto* cmd = app.add_subcommand("bench", "Time the engine's hot loop on the reference scene");
  cmd->add_option("--sizes", a->sizes, "numbers of free disks")->delimiter(',');
  cmd->add_option("--threads", a->threads, "OpenMP thread counts to time")->delimiter(',');
  cmd->add_option("--repeats", a->repeats, "measurements per size (the median is reported)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--seconds", a->seconds, "target duration of one measurement");
  cmd->add_option("--work-dir", a->work_dir, "where the prepared scenes go");
  cmd->add_option("--tile-from", a->tile_from,
                  "prepare a size N > this that is a multiple of it as N/this copies of this size's scene "
                  "side by side in x (default 4096; 0: compact every size itself)");
  cmd->add_option("--disk-order", a->disk_orders,
                  "memory order of the free disks, one measurement each: as_prepared, shuffled (a long "
                  "run's diffusion, taken to the end), sorted (shuffled, then re-sorted as runs of >= 2048 "
                  "disks are every strain)")
      ->delimiter(',')
      ->check(CLI::IsMember({"as_prepared", "shuffled", "sorted"}));
  cmd->add_option("--scene", a->scene_file,
                  "start from the final state of this run.h5 (or checkpoint.h5) instead of a prepared scene; "
                  "sizes that are multiples of its disk count are copies of it side by side in x")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--json", a->json, "one JSON object");
  cmd->add_option("--plan", a->plan,
                  "time planning instead: expand a two-axis grid family of about N runs (as dst check does), "
                  "with the peak memory")
      ->check(CLI::Range(1L, static_cast<long>(sweep::kHardMaxRunsPerFamily)));
  cmd->add_flag("--per-strain", a->per_strain,
                "also time CPU per unit strain of euler and rkc on the 948-disk scene at J = 1e-3 and 1e-4");
  cmd->callback([a] { exit_code() = BenchCommand(*a); });
}

}  // namespace dst::app
