// dst bench [--json] [--sizes 256,948,...] [--repeats R] [--threads T]
// Times the hot loop on the reference scene (docs/performance.md): ns per particle
// per step, steps and seconds per unit strain, for several system sizes, in R
// rounds that each time every configuration once, with each size's cost relative
// to the smallest size's within each round (the flatness in N).
// dst bench --plan N: times planning instead (expanding a two-axis grid family of
// about N runs, as `dst check` and `dst make -n` do), with the peak memory.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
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

// A scene of the size sweep in one disk order.
struct BenchScene {
  int n = 0;
  std::string order_name, prepared;
  RunConfig config;
  RunArchive archive;
  double index_distance = 0.0;  // MedianContactIndexDistance
};

// One configuration of the size sweep (a scene and a thread count), its step count
// and, once measured, one timing per round.
struct BenchCase {
  const BenchScene* scene = nullptr;
  int threads = 1;
  long steps = 0;
  std::vector<StepTiming> rounds;
  std::vector<double> NsPerParticleStep() const {
    std::vector<double> ns;
    for (const StepTiming& t : rounds) ns.push_back(t.ns_per_particle_step);
    return ns;
  }
};

// What one configuration's rounds give against another's: the ratio of the medians,
// and the ratio taken within each round (a slow minute of the machine slows both
// terms of it, so it cancels) with its median, smallest and largest value.
struct RoundRatios {
  double of_medians = 0.0;
  std::vector<double> rounds;
  double median = 0.0, min = 0.0, max = 0.0;
};

RoundRatios RatiosOf(const BenchCase& c, const BenchCase& reference) {
  const std::vector<double> ns = c.NsPerParticleStep(), reference_ns = reference.NsPerParticleStep();
  RoundRatios r;
  r.of_medians = Median(ns) / Median(reference_ns);
  for (std::size_t k = 0; k < ns.size(); ++k) r.rounds.push_back(ns[k] / reference_ns[k]);
  r.median = Median(r.rounds);
  r.min = *std::min_element(r.rounds.begin(), r.rounds.end());
  r.max = *std::max_element(r.rounds.begin(), r.rounds.end());
  return r;
}

// The scenes of every size in every disk order, in the order of the command line.
std::deque<BenchScene> SizeSweepScenes(const BenchArgs& a, const std::string& work,
                                       const std::optional<RunArchive>& saved) {
  std::deque<BenchScene> scenes;  // a deque: the cases point into it
  for (int n : a.sizes) {
    RunConfig scene_config;
    std::string prepared;
    std::optional<RunArchive> scene = SceneOfSize(a, work, saved, n, &scene_config, &prepared);
    if (!scene) continue;
    for (const std::string& order_name : a.disk_orders) {
      BenchScene& b = scenes.emplace_back();
      b.n = n;
      b.order_name = order_name;
      b.prepared = prepared;
      b.config = scene_config;
      b.archive = WithDiskOrder(*scene, DiskOrderNamed(order_name));
      b.index_distance = MedianContactIndexDistance(b.archive);
    }
  }
  return scenes;
}

// Every scene at every thread count, its step count calibrated to about a.seconds a
// measurement, then timed round-robin: each round times every configuration once.
std::vector<BenchCase> TimedCases(const BenchArgs& a, const std::deque<BenchScene>& scenes) {
  std::vector<BenchCase> cases;
  std::vector<TimedCase> timed;
  for (const BenchScene& scene : scenes)
    for (int threads : a.threads) {
      const StepTiming probe = TimeSteps(scene.config, scene.archive, 200, threads);
      const long steps = std::max<long>(500, static_cast<long>(a.seconds / (probe.seconds / 200.0)));
      cases.push_back({&scene, threads, steps, {}});
      timed.push_back({&scene.config, &scene.archive, threads, steps});
    }
  std::vector<std::vector<StepTiming>> timings = TimeInRounds(timed, a.repeats);
  for (std::size_t c = 0; c < cases.size(); ++c) cases[c].rounds = std::move(timings[c]);
  return cases;
}

// The --json row of one configuration, against `smallest` (the smallest size's
// configuration of the same thread count and disk order).
nlohmann::json SizeRow(const BenchArgs& a, const BenchCase& c, const RoundRatios& ratio, int smallest_n) {
  const BenchScene& scene = *c.scene;
  const StepTiming& t = c.rounds.back();  // all but the time are the same each round
  std::vector<double> per_pair;
  for (const StepTiming& round : c.rounds) per_pair.push_back(round.ns_per_pair_step);
  const double med = Median(c.NsPerParticleStep());
  return {{"n", scene.n},
          {"particles", t.particles},
          {"threads", c.threads},
          {"steps", c.steps},
          {"prepared", scene.prepared},
          {"disk_order", scene.order_name},
          {"median_contact_index_distance", scene.index_distance},
          {"repeats", a.repeats},
          {"ns_per_particle_step", med},
          {"ns_per_particle_step_all", c.NsPerParticleStep()},
          {"ns_per_pair_step", Median(per_pair)},
          {"smallest_n", smallest_n},
          {"ratio_to_smallest_n", ratio.of_medians},
          {"ratio_to_smallest_n_rounds", ratio.rounds},
          {"ratio_to_smallest_n_round_median", ratio.median},
          {"ratio_to_smallest_n_round_min", ratio.min},
          {"ratio_to_smallest_n_round_max", ratio.max},
          {"steps_per_strain", t.steps_per_strain},
          {"seconds_per_strain", med * 1e-9 * t.particles * t.steps_per_strain},
          {"pairs_per_particle", t.pairs_per_particle},
          {"contacts_per_particle", t.contacts_per_particle},
          {"list_builds_per_1000_steps",
           1000.0 * static_cast<double>(t.list_builds) / static_cast<double>(c.steps)}};
}

// Times the size sweep into out["sizes"] and out["flatness"] (and, for N = 948 on
// one thread as prepared, the top-level numbers); prints the table unless --json.
void SizeSweep(const BenchArgs& a, const std::string& work, const std::optional<RunArchive>& saved,
               nlohmann::json& out) {
  const std::deque<BenchScene> scenes = SizeSweepScenes(a, work, saved);
  const std::vector<BenchCase> cases = TimedCases(a, scenes);
  int smallest = 0, largest = 0;
  for (const BenchScene& scene : scenes) {
    smallest = smallest == 0 ? scene.n : std::min(smallest, scene.n);
    largest = std::max(largest, scene.n);
  }
  const auto smallest_like = [&](const BenchCase& like) -> const BenchCase& {
    for (const BenchCase& c : cases)
      if (c.scene->n == smallest && c.threads == like.threads && c.scene->order_name == like.scene->order_name)
        return c;
    throw std::logic_error("dst bench: every size is timed in every thread count and disk order");
  };
  if (!a.json)
    fmt::print("{:>7} {:>7} {:>12} {:>12} {:>14} {:>10} {:>12} {:>8} {:>10} {:>21}\n", "N", "threads",
               "ns/(p step)", "steps/strain", "s/strain", "pairs/p", "disk order", "|i-j|", "ns/(pair)",
               fmt::format("/ N={}: rounds", smallest));
  out["sizes"] = nlohmann::json::array();
  nlohmann::json flatness = nlohmann::json::array();
  for (const BenchCase& c : cases) {
    const RoundRatios ratio = RatiosOf(c, smallest_like(c));
    const nlohmann::json row = SizeRow(a, c, ratio, smallest);
    out["sizes"].push_back(row);
    if (c.scene->n == 948 && c.threads == 1 && c.scene->order_name == ToString(BenchDiskOrder::kAsPrepared) &&
        !saved) {
      out["ns_per_particle_step"] = row["ns_per_particle_step"];
      out["steps_per_strain"] = row["steps_per_strain"];
      out["seconds_per_strain"] = row["seconds_per_strain"];
    }
    if (c.scene->n == largest)
      flatness.push_back({{"threads", c.threads},
                          {"disk_order", c.scene->order_name},
                          {"ratio", ratio.median},
                          {"ratio_min", ratio.min},
                          {"ratio_max", ratio.max},
                          {"ratio_of_medians", ratio.of_medians},
                          {"ratio_rounds", ratio.rounds}});
    if (!a.json)
      fmt::print("{:>7} {:>7} {:>12.2f} {:>12.4g} {:>14.3g} {:>10.2f} {:>12} {:>8.0f} {:>10.3f} {:>21}\n",
                 c.scene->n, c.threads, row["ns_per_particle_step"].get<double>(),
                 row["steps_per_strain"].get<double>(), row["seconds_per_strain"].get<double>(),
                 row["pairs_per_particle"].get<double>(), c.scene->order_name, c.scene->index_distance,
                 row["ns_per_pair_step"].get<double>(),
                 fmt::format("{:.3f} ({:.3f}-{:.3f})", ratio.median, ratio.min, ratio.max));
  }
  out["flatness"] = {{"smallest_n", smallest}, {"largest_n", largest}, {"rounds", a.repeats},
                     {"configurations", flatness}};
  if (!a.json && largest > smallest)
    for (const auto& f : flatness)
      fmt::print("flatness, {} thread(s), {}: N = {} over N = {} per particle-step, the median of {} rounds' "
                 "ratios: {:.3f} ({:.3f}-{:.3f})\n",
                 f["threads"].get<int>(), f["disk_order"].get<std::string>(), largest, smallest, a.repeats,
                 f["ratio"].get<double>(), f["ratio_min"].get<double>(), f["ratio_max"].get<double>());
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
  out["rounds"] = a.repeats;
  std::optional<RunArchive> saved;
  if (!a.scene_file.empty()) saved = ReadRunArchive(a.scene_file);
  SizeSweep(a, work, saved, out);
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
  cmd->add_option("--repeats", a->repeats,
                  "rounds: each round times every size, thread count and disk order once (the median over "
                  "rounds is reported, and each row's ratio to the smallest size within each round)")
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
