// What the runs a dst make would start will cost, in CPU seconds, estimated from
// the finished runs of the results folder (docs/workflows.md, dst make -n): a run's
// own replica group first, else the median of its family's finished runs at the
// same shear rate, else no estimate. A run that goes on from a shorter finished
// run costs its extra shear only. Only records are read: the engine knows nothing
// of this.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "dst/engine/config.hpp"
#include "dst/sweep/executor.hpp"

namespace dst::sweep {

// The axis along which a family's table orders its rows by shear rate, and a run's
// value on it: control.J under pressure control, control.rate under volume control
// (where the table's J is measured, not imposed; FillControls in family.cpp).
struct RateAxis {
  const char* name = "J";  // "J" or "rate", as the family file's values: name it
  double value = std::numeric_limits<double>::quiet_NaN();
};
RateAxis RateAxisOf(const dst::RunConfig& config);

// What one finished run's record says it cost, and what an estimate matches it by.
struct FinishedRunCost {
  std::string id;
  std::vector<std::string> families;
  std::string replica_key;  // ReplicaKey of its configuration
  RateAxis rate;
  // summary.cpu_seconds; records without it (or with null/NaN) give their wall
  // seconds, which bound the CPU time of a one-thread run from above; NaN: neither.
  double cpu_seconds = std::numeric_limits<double>::quiet_NaN();
  double strain = std::numeric_limits<double>::quiet_NaN();  // the shear it reached
  // The most shear its configuration allowed (ShearLength: run.strain, or less by
  // run.max_time); NaN when the configuration no longer loads.
  double allowed_strain = std::numeric_limits<double>::quiet_NaN();
  // What a unit of time costs it in steps, relatively: k_n / dt_factor (dt =
  // dt_factor (beta/2) min zeta / k_n). Comparable between runs of one stepper
  // (the integrator, and rkc's stages and damping); NaN when the config no longer loads.
  double steps_per_time = std::numeric_limits<double>::quiet_NaN();
  std::string stepper;
  bool stopped_at_target = false;  // it met run.target_rel_error before its allowance
  bool current_physics = true;  // physics_version is this dst's
};

// Every run under results_dir/runs whose record ended successfully, of any physics
// version (the same configuration is the same scene, so it costs the same). A
// record whose configuration this dst no longer loads (a key removed since) is in
// no replica group but still counts at its J; records that do not parse are passed by.
std::vector<FinishedRunCost> ReadFinishedRunCosts(const std::string& results_dir);

enum class CostSource {
  kReplicaGroup,   // the median of its finished replicas (the same config but system.seed)
  kSameRate,       // the median of its families' finished runs at the same J (or rate)
  kShorterRun,     // goes on from a shorter run: that run's CPU time per strain × the extra strain
  kNone,
};

struct RunCostEstimate {
  CostSource source = CostSource::kNone;
  double cpu_seconds = std::numeric_limits<double>::quiet_NaN();  // NaN with kNone
  std::size_t runs = 0;           // the finished runs the median is of (1 for kShorterRun)
  bool older_physics = false;     // they are of an older physics version (none of this one)
  // kSameRate: some of those runs were allowed another shear (run.strain, run.max_time)
  // than this one, and their costs were scaled to its allowance (EstimateRunCost).
  bool scaled_to_allowed_shear = false;
  // kSameRate: some of those runs stepped with another run.dt_factor or contact.kn
  // (and the same stepper), and their costs were scaled by the steps per unit time.
  bool scaled_to_time_step = false;
  RateAxis rate;                  // the run's own, for messages
  std::string continued_from;     // kShorterRun: the run it goes on from
  double extra_strain = 0;        // kShorterRun: the shear beyond that run's
  bool source_stopped_at_target = false;  // kShorterRun: that run is this one as it stands
};

// The estimate for one run to do. continued_from: the id of the finished run it
// will go on from (PlannedContinuation), or "". A run of the family at the same J
// that was allowed another shear counts at its CPU time per strain times the shear
// this run is expected to reach: this run's allowance, or, if that run stopped at
// its target error, the shear it stopped at (when this run allows that much). So
// raising run.max_time near jamming, where runs end at it, costs in proportion.
// A run of the same stepper with another time step (run.dt_factor, contact.kn)
// counts times the ratio of steps per unit time: a dt series at one J is estimated
// per dt_factor, not at one median.
RunCostEstimate EstimateRunCost(const std::vector<FinishedRunCost>& finished, const RunTask& task,
                                const std::string& continued_from);

// EstimateRunCost for every task, in order, from the records of results_dir.
std::vector<RunCostEstimate> EstimateRunCosts(const std::string& results_dir, const std::vector<RunTask>& tasks);

// "the 135 runs to do cost about 12.4 CPU h (estimated for 127 from finished runs:
// 40 from their replica group, 87 from their family at the same J; 8 have no estimate)".
std::string DescribeTotalCost(const std::vector<RunCostEstimate>& estimates);

// One run's estimate for --explain: "costs about 2.1 CPU h (the median of its 3
// finished replicas)", or "no cost estimate (no finished run of its family at J=0.001)".
std::string DescribeRunCost(const RunCostEstimate& estimate);

// CPU seconds as the lines above print them: "40 CPU s", "12 CPU min", "12.4 CPU h".
std::string FormatCpuTime(double seconds);

}  // namespace dst::sweep
