#include "cost_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "continuation.hpp"
#include "dst/engine/simulation.hpp"
#include "dst/sweep/files.hpp"
#include "dst/sweep/record.hpp"
#include "dst/sweep/run_file.hpp"
#include "run_tree.hpp"
#include "table.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;

RateAxis RateAxisOf(const dst::RunConfig& config) {
  if (config.control.mode == ControlMode::kVolume) return {"rate", config.control.rate};
  return {"J", config.control.J};
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double FiniteNumberOr(const nlohmann::json& object, const char* key, double fallback) {
  if (!object.is_object() || !object.contains(key) || !object[key].is_number()) return fallback;
  const double value = object[key].get<double>();
  return std::isfinite(value) ? value : fallback;
}

// What the run cost: its CPU seconds, else (older records, or NaN written as null)
// its wall seconds, the summary's or the record's.
double RecordedCost(const nlohmann::json& record) {
  const nlohmann::json& summary = record["summary"];
  return FiniteNumberOr(summary, "cpu_seconds",
                        FiniteNumberOr(summary, "wall_seconds", FiniteNumberOr(record, "wall_seconds", kNaN)));
}

// A record's configuration, or nullopt when this dst no longer loads it (a key an
// older dst wrote and this one removed).
std::optional<dst::RunConfig> LoadedConfig(const YAML::Node& tree, const std::string& path) {
  try {
    return ResolveRunNode(tree, path).config;
  } catch (const std::exception&) {  // a ConfigError, or a value yaml-cpp cannot convert
    return std::nullopt;
  }
}

// RateAxisOf read from the canonical YAML itself (which names every key), for a
// configuration that no longer loads; nullopt when it lacks the keys.
std::optional<RateAxis> RateAxisOfTree(const YAML::Node& tree) {
  const YAML::Node control = tree["control"];
  if (!control.IsMap() || !control["mode"]) return std::nullopt;
  const bool volume = control["mode"].as<std::string>() == ToString(ControlMode::kVolume);
  const YAML::Node value = control[volume ? "rate" : "J"];
  if (!value) return std::nullopt;
  return RateAxis{volume ? "rate" : "J", value.as<double>()};
}

// Steps per unit time, relatively (FinishedRunCost::steps_per_time), and the stepper
// within which that compares.
double StepsPerTime(const dst::RunConfig& config) { return config.contact.kn / config.run.dt_factor; }

std::string StepperOf(const dst::RunConfig& config) {
  if (config.run.integrator != Integrator::kRkc) return ToString(config.run.integrator);
  return fmt::format("rkc s={} eps={}", config.run.rkc_stages, config.run.rkc_damping);
}

// The record of a finished run, or nullopt: not readable, not a record, not a
// successful end, or a configuration of which not even the J can be read.
std::optional<FinishedRunCost> ReadFinishedRun(const std::string& results_dir, const std::string& id) {
  const std::string path = PathsFor(results_dir, id).record;
  std::optional<std::string> text;
  try {
    text = ReadFileText(path);
  } catch (const std::exception&) {
    return std::nullopt;  // not a regular file: InspectRun reports it, an estimate passes it by
  }
  if (!text) return std::nullopt;
  const nlohmann::json record = nlohmann::json::parse(*text, nullptr, false);
  if (!record.is_object() || !record.value("summary", nlohmann::json()).is_object() ||
      !record.value("resolved_yaml", nlohmann::json()).is_string() ||
      !IsSuccessfulTermination(record["summary"].value("termination", "")))
    return std::nullopt;
  FinishedRunCost run;
  try {
    const YAML::Node tree = ParseYamlText(record["resolved_yaml"].get<std::string>(), path);
    if (const std::optional<dst::RunConfig> config = LoadedConfig(tree, path)) {
      run.replica_key = ReplicaKey(*config);
      run.rate = RateAxisOf(*config);
      run.allowed_strain = ShearLength(*config);
      run.steps_per_time = StepsPerTime(*config);
      run.stepper = StepperOf(*config);
    } else if (const std::optional<RateAxis> rate = RateAxisOfTree(tree)) {
      run.rate = *rate;  // a configuration of an older dst: in no replica group, but at a known J
    } else {
      return std::nullopt;
    }
  } catch (const std::exception&) {
    return std::nullopt;  // resolved_yaml is not YAML, or its J is no number
  }
  run.id = id;
  for (const auto& family : record.value("families", nlohmann::json::array()))
    if (family.is_string()) run.families.push_back(family.get<std::string>());
  run.cpu_seconds = RecordedCost(record);
  run.strain = FiniteNumberOr(record["summary"], "strain", kNaN);
  run.stopped_at_target = record["summary"].value("termination", "") == ToString(dst::Termination::kTargetErrorReached);
  run.current_physics = record.value("physics_version", -1) == dst::kPhysicsVersion;
  return run;
}

bool SharesAFamily(const FinishedRunCost& run, const RunTask& task) {
  return std::any_of(run.families.begin(), run.families.end(), [&](const std::string& family) {
    return std::find(task.families.begin(), task.families.end(), family) != task.families.end();
  });
}

bool SameRate(const RateAxis& a, const RateAxis& b) {
  return std::string_view(a.name) == b.name &&
         std::abs(a.value - b.value) <= 1e-9 * std::max(std::abs(a.value), std::abs(b.value));
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// What the run to estimate asks for: its allowed shear, and its time step.
struct Demand {
  double allowed_strain;
  double steps_per_time;
  std::string stepper;
};

Demand DemandOf(const dst::RunConfig& config) { return {ShearLength(config), StepsPerTime(config), StepperOf(config)}; }

bool Differs(double a, double b) { return std::abs(a - b) > 1e-9 * std::max(std::abs(a), std::abs(b)); }

// Flags of the runs a median is of: whose cost was scaled, and how.
struct Scaled {
  bool shear = false;
  bool time_step = false;
};

// What a finished run's cost says of a run demanding `demand`: its own cost when
// the allowances agree (or either is unknown), else its CPU time per strain times
// the shear the new run is expected to reach (EstimateRunCost in the header). The
// compaction and settling do not scale, so a longer allowance errs high. Of the same
// stepper with another time step, times the ratio of steps per unit time (the
// preparation steps at the same dt, so that holds for the whole run).
double CostAtDemand(const FinishedRunCost& run, const Demand& demand, Scaled* scaled) {
  double cost = run.cpu_seconds;
  if (std::isfinite(demand.allowed_strain) && std::isfinite(run.allowed_strain) && run.strain > 0 &&
      Differs(demand.allowed_strain, run.allowed_strain)) {
    const double expected = run.stopped_at_target ? std::min(run.strain, demand.allowed_strain) : demand.allowed_strain;
    scaled->shear = true;
    cost = cost / run.strain * expected;
  }
  if (run.stepper == demand.stepper && std::isfinite(run.steps_per_time) && std::isfinite(demand.steps_per_time) &&
      Differs(run.steps_per_time, demand.steps_per_time)) {
    scaled->time_step = true;
    cost *= demand.steps_per_time / run.steps_per_time;
  }
  return cost;
}

// The median cost of the finished runs `matches` selects, of this physics version
// when it has any, else of older ones (the same scene costs the same), each taken
// at `demand`; nullopt when no such run says what it cost.
template <typename Matches>
std::optional<RunCostEstimate> MedianOf(const std::vector<FinishedRunCost>& finished, CostSource source,
                                        const Demand& demand, Matches matches) {
  std::vector<double> current, older;
  Scaled scaled_current, scaled_older;  // only the list the median uses counts
  for (const FinishedRunCost& run : finished) {
    if (!std::isfinite(run.cpu_seconds) || !matches(run)) continue;
    (run.current_physics ? current : older)
        .push_back(CostAtDemand(run, demand, run.current_physics ? &scaled_current : &scaled_older));
  }
  const std::vector<double>& used = current.empty() ? older : current;
  if (used.empty()) return std::nullopt;
  RunCostEstimate estimate;
  estimate.source = source;
  estimate.cpu_seconds = Median(used);
  estimate.runs = used.size();
  estimate.older_physics = current.empty();
  const Scaled& scaled = current.empty() ? scaled_older : scaled_current;
  estimate.scaled_to_allowed_shear = scaled.shear;
  estimate.scaled_to_time_step = scaled.time_step;
  return estimate;
}

// A run going on from a shorter one shears only the difference: the shorter run's
// CPU time per unit of strain times the extra strain. That run's time includes its
// compaction and settling, which the continuation does not repeat, so this errs high.
std::optional<RunCostEstimate> ExtraShearCost(const std::vector<FinishedRunCost>& finished, const RunTask& task,
                                              const std::string& continued_from) {
  const auto source = std::find_if(finished.begin(), finished.end(),
                                   [&](const FinishedRunCost& run) { return run.id == continued_from; });
  if (source == finished.end() || !std::isfinite(source->cpu_seconds) || !(source->strain > 0)) return std::nullopt;
  RunCostEstimate estimate;
  estimate.source = CostSource::kShorterRun;
  // A source that stopped on its error target is the longer run as it stands
  // (RunContext::TryContinue): nothing more to shear.
  estimate.source_stopped_at_target = source->stopped_at_target;
  estimate.extra_strain =
      source->stopped_at_target ? 0.0 : std::max(0.0, ShearLength(task.run.resolved.config) - source->strain);
  estimate.cpu_seconds = source->cpu_seconds / source->strain * estimate.extra_strain;
  estimate.runs = 1;
  estimate.older_physics = !source->current_physics;
  estimate.continued_from = continued_from;
  return estimate;
}

}  // namespace

std::vector<FinishedRunCost> ReadFinishedRunCosts(const std::string& results_dir) {
  std::vector<FinishedRunCost> finished;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(results_dir) / "runs", ec)) {
    if (auto run = ReadFinishedRun(results_dir, entry.path().filename().string())) finished.push_back(*run);
  }
  return finished;
}

RunCostEstimate EstimateRunCost(const std::vector<FinishedRunCost>& finished, const RunTask& task,
                                const std::string& continued_from) {
  const RateAxis rate = RateAxisOf(task.run.resolved.config);
  std::optional<RunCostEstimate> estimate;
  if (!continued_from.empty()) estimate = ExtraShearCost(finished, task, continued_from);
  if (!estimate) {
    const std::string key = ReplicaKey(task.run.resolved.config);
    estimate = MedianOf(finished, CostSource::kReplicaGroup, DemandOf(task.run.resolved.config),
                        [&](const FinishedRunCost& run) {
      return run.replica_key == key && SharesAFamily(run, task);
    });
  }
  if (!estimate) {
    estimate = MedianOf(finished, CostSource::kSameRate, DemandOf(task.run.resolved.config),
                        [&](const FinishedRunCost& run) {
      return SameRate(run.rate, rate) && SharesAFamily(run, task);
    });
  }
  RunCostEstimate result = estimate.value_or(RunCostEstimate{});
  result.rate = rate;
  return result;
}

std::vector<RunCostEstimate> EstimateRunCosts(const std::string& results_dir, const std::vector<RunTask>& tasks) {
  std::vector<RunCostEstimate> estimates;
  if (tasks.empty()) return estimates;
  const std::vector<FinishedRunCost> finished = ReadFinishedRunCosts(results_dir);
  for (const RunTask& task : tasks)
    estimates.push_back(EstimateRunCost(finished, task, PlannedContinuation(results_dir, task)));
  return estimates;
}

std::string FormatCpuTime(double seconds) {
  if (seconds < 59.5) return fmt::format("{:.0f} CPU s", seconds);
  if (seconds < 3600) return fmt::format("{:.0f} CPU min", seconds / 60);
  const double hours = seconds / 3600;
  return hours < 100 ? fmt::format("{:.3g} CPU h", hours) : fmt::format("{:.0f} CPU h", hours);
}

namespace {

std::string RateWords(const RateAxis& rate) { return fmt::format("{}={}", rate.name, rate.value); }

// "J", "rate" or "J or rate": the axes the estimates of `source` (kNone: of every run) were matched on.
std::string AxisWords(const std::vector<RunCostEstimate>& estimates, CostSource source) {
  std::set<std::string> names;
  for (const RunCostEstimate& e : estimates)
    if (e.source == source || source == CostSource::kNone) names.insert(e.rate.name);
  return fmt::format("{}", fmt::join(names, " or "));
}

std::size_t CountOf(const std::vector<RunCostEstimate>& estimates, CostSource source) {
  return static_cast<std::size_t>(std::count_if(estimates.begin(), estimates.end(),
                                                [&](const RunCostEstimate& e) { return e.source == source; }));
}

}  // namespace

std::string DescribeTotalCost(const std::vector<RunCostEstimate>& estimates) {
  const std::size_t total = estimates.size();
  const std::size_t without = CountOf(estimates, CostSource::kNone);
  const char* runs = total == 1 ? "run to do" : "runs to do";
  if (without == total)
    return fmt::format("the {} {} {} no cost estimate (no finished run of their family at the same {})", total, runs,
                       total == 1 ? "has" : "have", AxisWords(estimates, CostSource::kNone));
  double seconds = 0;
  for (const RunCostEstimate& e : estimates)
    if (e.source != CostSource::kNone) seconds += e.cpu_seconds;
  std::vector<std::string> parts;
  if (std::size_t n = CountOf(estimates, CostSource::kReplicaGroup)) parts.push_back(fmt::format("{} from their replica group", n));
  if (std::size_t n = CountOf(estimates, CostSource::kSameRate))
    parts.push_back(fmt::format("{} from their family at the same {}", n, AxisWords(estimates, CostSource::kSameRate)));
  if (std::size_t n = CountOf(estimates, CostSource::kShorterRun))
    parts.push_back(fmt::format("{} from the shorter run they go on from (its extra shear only)", n));
  std::string line = fmt::format("the {} {} {} about {} (estimated for {} from finished runs: {}", total, runs,
                                 total == 1 ? "costs" : "cost", FormatCpuTime(seconds), total - without,
                                 fmt::join(parts, ", "));
  if (without > 0) line += fmt::format("; {} {} no estimate", without, without == 1 ? "has" : "have");
  return line + ")";
}

std::string DescribeRunCost(const RunCostEstimate& e) {
  // "the median of 3 finished runs", "1 finished run", of an older physics version when so
  const std::string runs = fmt::format("{}{} finished run{}{}", e.runs == 1 ? "" : "the median of ", e.runs,
                                       e.runs == 1 ? "" : "s", e.older_physics ? " of an older physics version" : "");
  switch (e.source) {
    case CostSource::kReplicaGroup:
      return fmt::format("costs about {} ({} of its replica group)", FormatCpuTime(e.cpu_seconds), runs);
    case CostSource::kSameRate:
      return fmt::format("costs about {} ({} of its family at {}{}{})", FormatCpuTime(e.cpu_seconds), runs,
                         RateWords(e.rate),
                         e.scaled_to_allowed_shear ? ", at their CPU time per strain, scaled to this run's allowed shear"
                                                   : "",
                         e.scaled_to_time_step ? ", scaled to this run's time step (k_n / dt_factor)" : "");
    case CostSource::kShorterRun:
      if (e.source_stopped_at_target)
        return fmt::format("costs nothing to speak of ({} stopped on its error target, where this run stops too)",
                           e.continued_from);
      return fmt::format("costs about {} (the extra strain {:g} beyond {}, at that run's CPU time per strain)",
                         FormatCpuTime(e.cpu_seconds), e.extra_strain, e.continued_from);
    case CostSource::kNone: break;
  }
  return fmt::format("no cost estimate (no finished run of its family at {})", RateWords(e.rate));
}

}  // namespace dst::sweep
