#include "cost_estimate.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dst/engine/simulation.hpp"
#include "dst/sweep/run_file.hpp"
#include "test_support.hpp"

namespace dst::sweep {
namespace {

using testing::ScratchDir;

RunConfig StatePoint(double J, double fcl, std::uint64_t seed = 1) {
  RunConfig c;
  c.friction.model = FrictionModel::kCriticalLoad;
  c.friction.fcl = fcl;
  c.control.J = J;
  c.system.seed = seed;
  return c;
}

struct Finished {
  std::string id;
  RunConfig config;
  nlohmann::json cost;  // the summary's cost keys: cpu_seconds, wall_seconds, strain
  std::vector<std::string> families = {"fam"};
  int physics_version = dst::kPhysicsVersion;
  std::string termination = "completed";
};

// A hand-made record: only what an estimate reads, beside the keys of a real one.
void WriteRecord(const ScratchDir& dir, const Finished& run, const std::string& resolved_yaml = "") {
  nlohmann::json summary = {{"schema", "dst.run_summary"}, {"schema_version", 1}, {"termination", run.termination}};
  summary.update(run.cost);
  const nlohmann::json record = {{"schema", "dst.run_record"},
                                 {"schema_version", 1},
                                 {"id", run.id},
                                 {"physics_version", run.physics_version},
                                 {"families", run.families},
                                 {"warm_start_from", ""},
                                 {"resolved_yaml", resolved_yaml.empty() ? CanonicalYaml(run.config) : resolved_yaml},
                                 {"summary", summary}};
  dir.Write("runs/" + run.id + "/record.json", record.dump(2));
}

nlohmann::json Cpu(double seconds) { return {{"cpu_seconds", seconds}, {"wall_seconds", 3 * seconds}, {"strain", 20}}; }

RunTask Task(const RunConfig& config, std::vector<std::string> families = {"fam"}) {
  RunTask task;
  task.run.id = "todo";
  task.run.resolved.config = config;
  task.run.resolved.resolved_yaml = CanonicalYaml(config);
  task.families = std::move(families);
  return task;
}

// Three replicas of (J 0.01, fcl 0.1), one other state point at that J, one run at
// another J, and a run of another family at J 0.01.
void WriteFamily(const ScratchDir& dir) {
  WriteRecord(dir, {"r1", StatePoint(0.01, 0.1, 1), Cpu(100)});
  WriteRecord(dir, {"r2", StatePoint(0.01, 0.1, 2), Cpu(320)});
  WriteRecord(dir, {"r3", StatePoint(0.01, 0.1, 3), Cpu(200)});
  WriteRecord(dir, {"other_fcl", StatePoint(0.01, 0.3), Cpu(1000)});
  WriteRecord(dir, {"other_j", StatePoint(0.03, 0.1), Cpu(5)});
  WriteRecord(dir, {"other_family", StatePoint(0.01, 0.5), Cpu(7), {"elsewhere"}});
}

RunCostEstimate EstimateFromFolder(const ScratchDir& dir, const RunTask& task, const std::string& from = "") {
  return EstimateRunCost(ReadFinishedRunCosts(dir.path().string()), task, from);
}

TEST(CostEstimate, ReplicaGroupIsTheMedianOfTheFinishedReplicas) {
  ScratchDir dir;
  WriteFamily(dir);
  const RunCostEstimate e = EstimateFromFolder(dir, Task(StatePoint(0.01, 0.1, 4)));
  EXPECT_EQ(e.source, CostSource::kReplicaGroup);
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 200);  // the median of 100, 320, 200; other_fcl's 1000 is not a replica
  EXPECT_EQ(e.runs, 3u);
  EXPECT_FALSE(e.older_physics);
}

TEST(CostEstimate, WithoutReplicasTheMedianOfTheFamilyAtTheSameJ) {
  ScratchDir dir;
  WriteFamily(dir);
  const RunCostEstimate e = EstimateFromFolder(dir, Task(StatePoint(0.01, 0.2)));
  EXPECT_EQ(e.source, CostSource::kSameRate);
  // 100, 200, 320, 1000: other_j (another J) and other_family (another family) do not count.
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 260);
  EXPECT_EQ(e.runs, 4u);
  EXPECT_EQ(std::string(e.rate.name), "J");
  EXPECT_DOUBLE_EQ(e.rate.value, 0.01);
}

TEST(CostEstimate, NoFinishedRunOfTheFamilyAtThatJIsNoEstimate) {
  ScratchDir dir;
  WriteFamily(dir);
  const RunCostEstimate e = EstimateFromFolder(dir, Task(StatePoint(0.1, 0.1)));
  EXPECT_EQ(e.source, CostSource::kNone);
  EXPECT_TRUE(std::isnan(e.cpu_seconds));
  // A family the folder has no record of at all.
  EXPECT_EQ(EstimateFromFolder(dir, Task(StatePoint(0.01, 0.1, 4), {"new_family"})).source, CostSource::kNone);
}

TEST(CostEstimate, ARunOfAnyOfItsFamiliesCounts) {
  ScratchDir dir;
  WriteFamily(dir);
  const RunCostEstimate e = EstimateFromFolder(dir, Task(StatePoint(0.01, 0.5, 2), {"new_family", "elsewhere"}));
  EXPECT_EQ(e.source, CostSource::kReplicaGroup);
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 7);
}

TEST(CostEstimate, ThisPhysicsVersionIsPreferredToAnOlderOne) {
  ScratchDir dir;
  WriteRecord(dir, {"old", StatePoint(0.01, 0.1, 1), Cpu(1000), {"fam"}, dst::kPhysicsVersion - 1});
  WriteRecord(dir, {"new", StatePoint(0.01, 0.1, 2), Cpu(100)});
  RunCostEstimate e = EstimateFromFolder(dir, Task(StatePoint(0.01, 0.1, 3)));
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 100);
  EXPECT_FALSE(e.older_physics);
  // Older records alone are used: the same configuration is the same scene.
  e = EstimateFromFolder(dir, Task(StatePoint(0.01, 0.3)));
  EXPECT_EQ(e.source, CostSource::kSameRate);
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 100);
  std::filesystem::remove_all(dir.path() / "runs" / "new");
  e = EstimateFromFolder(dir, Task(StatePoint(0.01, 0.1, 3)));
  EXPECT_EQ(e.source, CostSource::kReplicaGroup);
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 1000);
  EXPECT_TRUE(e.older_physics);
}

TEST(CostEstimate, WithoutCpuSecondsTheWallSecondsAndWithoutEitherNothing) {
  ScratchDir dir;
  WriteRecord(dir, {"null_cpu", StatePoint(0.01, 0.1, 1), {{"cpu_seconds", nullptr}, {"wall_seconds", 50}}});
  WriteRecord(dir, {"no_cpu", StatePoint(0.01, 0.1, 2), {{"wall_seconds", 70}}});
  WriteRecord(dir, {"no_cost", StatePoint(0.03, 0.1, 1), {{"strain", 20}}});
  RunCostEstimate e = EstimateFromFolder(dir, Task(StatePoint(0.01, 0.1, 3)));
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 60);  // the median of 50 and 70
  EXPECT_EQ(EstimateFromFolder(dir, Task(StatePoint(0.03, 0.1, 2))).source, CostSource::kNone);
}

TEST(CostEstimate, OnlyRunsThatEndedWellCount) {
  ScratchDir dir;
  Finished blown_up{"blown", StatePoint(0.01, 0.1, 1), Cpu(10)};
  blown_up.termination = "blow_up";
  WriteRecord(dir, blown_up);
  Finished reached{"reached", StatePoint(0.01, 0.1, 2), Cpu(40)};
  reached.termination = "target_error_reached";
  WriteRecord(dir, reached);
  dir.Write("runs/broken/record.json", "{not json");
  const RunCostEstimate e = EstimateFromFolder(dir, Task(StatePoint(0.01, 0.1, 3)));
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 40);
  EXPECT_EQ(e.runs, 1u);
}

TEST(CostEstimate, AConfigurationThatNoLongerLoadsCountsAtItsJOnly) {
  ScratchDir dir;
  // An older dst wrote a key this one does not know: no replica of anything, but at J 0.01.
  const std::string older = CanonicalYaml(StatePoint(0.01, 0.1, 1)) + "retired:\n  key: 1\n";
  WriteRecord(dir, {"older", StatePoint(0.01, 0.1, 1), Cpu(80)}, older);
  const RunCostEstimate e = EstimateFromFolder(dir, Task(StatePoint(0.01, 0.1, 2)));
  EXPECT_EQ(e.source, CostSource::kSameRate);
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 80);
}

TEST(CostEstimate, VolumeControlMatchesByRate) {
  ScratchDir dir;
  RunConfig volume;
  volume.control.mode = ControlMode::kVolume;
  volume.control.rate = 0.01;
  volume.control.phi = 0.8;
  WriteRecord(dir, {"volume", volume, Cpu(30)});
  WriteRecord(dir, {"pressure_j", StatePoint(0.01, 0.1), Cpu(9)});  // J = 0.01 is not rate = 0.01
  RunConfig other_phi = volume;
  other_phi.control.phi = 0.7;
  const RunCostEstimate e = EstimateFromFolder(dir, Task(other_phi));
  EXPECT_EQ(e.source, CostSource::kSameRate);
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 30);
  EXPECT_EQ(std::string(e.rate.name), "rate");
}

TEST(CostEstimate, ALongerRunCostsItsExtraShearAtItsSourcesRate) {
  ScratchDir dir;
  RunConfig shorter = StatePoint(0.01, 0.1);
  shorter.run.strain = 4;
  WriteRecord(dir, {"shorter", shorter, {{"cpu_seconds", 400}, {"strain", 4}}});
  WriteRecord(dir, {"replica", StatePoint(0.01, 0.1, 2), Cpu(5000)});
  RunConfig longer = StatePoint(0.01, 0.1);
  longer.run.strain = 10;
  const RunCostEstimate e = EstimateFromFolder(dir, Task(longer), "shorter");
  EXPECT_EQ(e.source, CostSource::kShorterRun);
  EXPECT_DOUBLE_EQ(e.extra_strain, 6);
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 600);  // 100 CPU s per strain, 6 more strain
  EXPECT_EQ(e.continued_from, "shorter");
  // A source that says nothing of its cost: the ordinary estimate, a full run's.
  EXPECT_EQ(EstimateFromFolder(dir, Task(longer), "unknown").source, CostSource::kSameRate);
  // A source that stopped on its error target is the longer run as it stands
  // (the engine's Continuation.ASourceThatStoppedOnItsTarget*): nothing to shear.
  WriteRecord(dir, {"on_target", shorter, {{"cpu_seconds", 400}, {"strain", 3}}, {"fam"}, dst::kPhysicsVersion,
                    "target_error_reached"});
  const RunCostEstimate t = EstimateFromFolder(dir, Task(longer), "on_target");
  EXPECT_EQ(t.source, CostSource::kShorterRun);
  EXPECT_TRUE(t.source_stopped_at_target);
  EXPECT_DOUBLE_EQ(t.extra_strain, 0);
  EXPECT_DOUBLE_EQ(t.cpu_seconds, 0);
  EXPECT_EQ(DescribeRunCost(t), "costs nothing to speak of (on_target stopped on its error target, where this run "
                                "stops too)");
}

// Near jamming runs end at run.max_time: raising it costs in proportion. A run of
// the family allowed another shear counts at its CPU time per strain times the shear
// the new run is expected to reach; one that stopped at its target error is expected
// to stop there again.
TEST(CostEstimate, AnotherAllowedShearScalesTheFamilysCosts) {
  ScratchDir dir;
  RunConfig ended_at_its_limit = StatePoint(1e-5, 0.1);
  ended_at_its_limit.run.strain = 5;
  WriteRecord(dir, {"limit", ended_at_its_limit, {{"cpu_seconds", 500}, {"strain", 5}}});  // 100 CPU s per strain
  RunConfig met_its_target = StatePoint(1e-5, 0.3);
  met_its_target.run.strain = 5;
  WriteRecord(dir, {"target", met_its_target, {{"cpu_seconds", 240}, {"strain", 3}}, {"fam"}, dst::kPhysicsVersion,
                    "target_error_reached"});  // 80 CPU s per strain, stopped at 3

  RunConfig longer = StatePoint(1e-5, 0.2);
  longer.run.strain = 20;
  RunCostEstimate e = EstimateFromFolder(dir, Task(longer));
  EXPECT_EQ(e.source, CostSource::kSameRate);
  EXPECT_TRUE(e.scaled_to_allowed_shear);
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 0.5 * (100 * 20 + 240));  // 2000 (20 strain) and 240 (stops at 3 again)
  EXPECT_NE(DescribeRunCost(e).find("scaled to this run's allowed shear"), std::string::npos) << DescribeRunCost(e);

  // The allowance set by run.max_time instead: the same rule, at ShearLength.
  RunConfig by_time = longer;
  by_time.run.strain = 5000;
  by_time.run.max_time = 1.5e6;
  ASSERT_GT(ShearLength(by_time), 5);
  ASSERT_LT(ShearLength(by_time), 5000);
  e = EstimateFromFolder(dir, Task(by_time));
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 0.5 * (100 * ShearLength(by_time) + 240));

  // A shorter allowance: the limited run costs its share; the other would stop before its target.
  RunConfig shorter = StatePoint(1e-5, 0.2);
  shorter.run.strain = 2;
  e = EstimateFromFolder(dir, Task(shorter));
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 0.5 * (100 * 2 + 80 * 2));

  // The same allowance: the recorded costs as they are.
  RunConfig same = StatePoint(1e-5, 0.2);
  same.run.strain = 5;
  e = EstimateFromFolder(dir, Task(same));
  EXPECT_FALSE(e.scaled_to_allowed_shear);
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 0.5 * (500 + 240));
  EXPECT_EQ(DescribeRunCost(e).find("scaled"), std::string::npos);
}

// A dt series at one J: each dt_factor is estimated at its own steps per unit time
// (k_n / dt_factor), from a run of the same stepper; another stepper is not scaled.
TEST(CostEstimate, AnotherTimeStepScalesTheFamilysCosts) {
  ScratchDir dir;
  RunConfig done = StatePoint(1e-4, 0.1);
  done.run.dt_factor = 0.4;
  WriteRecord(dir, {"done", done, {{"cpu_seconds", 100}, {"strain", done.run.strain}}});

  RunConfig smaller_step = StatePoint(1e-4, 0.2);
  smaller_step.run.dt_factor = 0.1;
  RunCostEstimate e = EstimateFromFolder(dir, Task(smaller_step));
  EXPECT_EQ(e.source, CostSource::kSameRate);
  EXPECT_TRUE(e.scaled_to_time_step);
  EXPECT_FALSE(e.scaled_to_allowed_shear);
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 400);
  EXPECT_NE(DescribeRunCost(e).find("scaled to this run's time step"), std::string::npos) << DescribeRunCost(e);

  RunConfig stiffer = StatePoint(1e-4, 0.2);
  stiffer.contact.kn = 2.5 * done.contact.kn;
  EXPECT_DOUBLE_EQ(EstimateFromFolder(dir, Task(stiffer)).cpu_seconds, 250);

  RunConfig same = StatePoint(1e-4, 0.2);
  e = EstimateFromFolder(dir, Task(same));
  EXPECT_FALSE(e.scaled_to_time_step);
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 100);
  EXPECT_EQ(DescribeRunCost(e).find("scaled"), std::string::npos);

  RunConfig other_stepper = smaller_step;
  other_stepper.run.integrator = Integrator::kRkc;
  e = EstimateFromFolder(dir, Task(other_stepper));
  EXPECT_FALSE(e.scaled_to_time_step);
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 100);
}

// Only the runs the median is of say whether it was scaled: an older version's run
// allowed another shear does not, when this version's runs are used.
TEST(CostEstimate, ScaledOnlyWhenTheRunsUsedWere) {
  ScratchDir dir;
  RunConfig older = StatePoint(1e-5, 0.1);
  older.run.strain = 5;
  WriteRecord(dir, {"older", older, {{"cpu_seconds", 500}, {"strain", 5}}, {"fam"}, dst::kPhysicsVersion - 1});
  RunConfig current = StatePoint(1e-5, 0.3);
  current.run.strain = 20;
  WriteRecord(dir, {"current", current, {{"cpu_seconds", 900}, {"strain", 20}}});
  RunConfig todo = StatePoint(1e-5, 0.2);
  todo.run.strain = 20;
  const RunCostEstimate e = EstimateFromFolder(dir, Task(todo));
  EXPECT_EQ(e.source, CostSource::kSameRate);
  EXPECT_DOUBLE_EQ(e.cpu_seconds, 900);
  EXPECT_FALSE(e.older_physics);
  EXPECT_FALSE(e.scaled_to_allowed_shear);
}

RunCostEstimate Made(CostSource source, double seconds, const char* axis = "J") {
  RunCostEstimate e;
  e.source = source;
  e.cpu_seconds = source == CostSource::kNone ? std::nan("") : seconds;
  e.runs = 3;
  e.rate = {axis, 0.001};
  return e;
}

TEST(CostEstimate, TheTotalLineCountsEachSource) {
  EXPECT_EQ(DescribeTotalCost({Made(CostSource::kReplicaGroup, 3600), Made(CostSource::kReplicaGroup, 7200),
                               Made(CostSource::kSameRate, 1800), Made(CostSource::kNone, 0)}),
            "the 4 runs to do cost about 3.5 CPU h (estimated for 3 from finished runs: 2 from their replica group, "
            "1 from their family at the same J; 1 has no estimate)");
  EXPECT_EQ(DescribeTotalCost({Made(CostSource::kShorterRun, 100)}),
            "the 1 run to do costs about 2 CPU min (estimated for 1 from finished runs: 1 from the shorter run they "
            "go on from (its extra shear only))");
  EXPECT_EQ(DescribeTotalCost({Made(CostSource::kSameRate, 60), Made(CostSource::kSameRate, 60, "rate")}),
            "the 2 runs to do cost about 2 CPU min (estimated for 2 from finished runs: 2 from their family at the "
            "same J or rate)");
  EXPECT_EQ(DescribeTotalCost({Made(CostSource::kNone, 0), Made(CostSource::kNone, 0)}),
            "the 2 runs to do have no cost estimate (no finished run of their family at the same J)");
}

TEST(CostEstimate, TheTotalOfAFolderIsTheSumOfItsEstimates) {
  ScratchDir dir;
  WriteFamily(dir);
  // A replica (200 s), a new fcl at J 0.01 (260 s), a new J (none); no run.h5: no continuation.
  const std::vector<RunCostEstimate> estimates = EstimateRunCosts(
      dir.path().string(), {Task(StatePoint(0.01, 0.1, 4)), Task(StatePoint(0.01, 0.2)), Task(StatePoint(0.1, 0.1))});
  ASSERT_EQ(estimates.size(), 3u);
  EXPECT_EQ(DescribeTotalCost(estimates),
            "the 3 runs to do cost about 8 CPU min (estimated for 2 from finished runs: 1 from their replica group, "
            "1 from their family at the same J; 1 has no estimate)");
}

TEST(CostEstimate, EachRunSaysWhereItsEstimateComesFrom) {
  RunCostEstimate replica = Made(CostSource::kReplicaGroup, 7560);
  EXPECT_EQ(DescribeRunCost(replica), "costs about 2.1 CPU h (the median of 3 finished runs of its replica group)");
  replica.runs = 1;
  replica.older_physics = true;
  EXPECT_EQ(DescribeRunCost(replica),
            "costs about 2.1 CPU h (1 finished run of an older physics version of its replica group)");
  EXPECT_EQ(DescribeRunCost(Made(CostSource::kSameRate, 40)),
            "costs about 40 CPU s (the median of 3 finished runs of its family at J=0.001)");
  RunCostEstimate longer = Made(CostSource::kShorterRun, 600);
  longer.continued_from = "abc";
  longer.extra_strain = 6;
  EXPECT_EQ(DescribeRunCost(longer),
            "costs about 10 CPU min (the extra strain 6 beyond abc, at that run's CPU time per strain)");
  EXPECT_EQ(DescribeRunCost(Made(CostSource::kNone, 0)), "no cost estimate (no finished run of its family at J=0.001)");
}

TEST(CostEstimate, CpuTimeInSecondsMinutesOrHours) {
  EXPECT_EQ(FormatCpuTime(40), "40 CPU s");
  EXPECT_EQ(FormatCpuTime(720), "12 CPU min");
  EXPECT_EQ(FormatCpuTime(12.4 * 3600), "12.4 CPU h");
  EXPECT_EQ(FormatCpuTime(3599), "60 CPU min");
  EXPECT_EQ(FormatCpuTime(1234 * 3600), "1234 CPU h");
}

}  // namespace
}  // namespace dst::sweep
