// The phase drivers, each on its own RunContext.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>

#include "phases.hpp"
#include "test_util.hpp"

namespace dst {
namespace {

RunOptions Options(const std::string& name) {
  RunOptions o;
  o.output_dir = testing::TempDir(name);
  return o;
}

RunConfig Small() {
  RunConfig c = testing::SmallPressureRun(2e-2, 120, 12.0);
  c.run.strain = 0.5;
  c.run.settle_strain = 0.0;
  return c;
}

TEST(Phases, CompactionToVolumeLandsTheWallOnPhi) {
  RunConfig c = Small();
  c.control.mode = ControlMode::kVolume;
  c.control.phi = 0.7;
  c.control.rate = 1e-2;
  RunContext run(c, Provenance{}, Options("phase_volume"));
  StartFresh(run);
  run.DeriveStateBounds();
  ASSERT_TRUE(run.need_compaction);
  ASSERT_TRUE(Compact(run)) << run.blow_up;
  EXPECT_GT(run.a.counters.compaction_steps, 0);
  EXPECT_NEAR(run.a.state.global_phi(), 0.7, 1e-12);
  EXPECT_EQ(run.a.state.v_top, 0.0);
  // Settling is for pressure control only.
  const long steps = run.a.counters.compaction_steps;
  EXPECT_TRUE(Settle(run));
  EXPECT_EQ(run.a.counters.compaction_steps, steps);
}

TEST(Phases, CompactionUnderLoadBalancesTheWallAndRestoresFriction) {
  const RunConfig c = Small();
  RunContext run(c, Provenance{}, Options("phase_pressure"));
  StartFresh(run);
  run.DeriveStateBounds();
  const double loose_gap = run.a.state.gap();
  ASSERT_TRUE(Compact(run)) << run.blow_up;
  EXPECT_LT(run.a.state.gap(), loose_gap);
  // The first stage is frictionless; the run's rule is back afterwards.
  EXPECT_EQ(run.fp.model, FrictionModel::kCriticalLoad);
  double wall_force = 0.0;
  for (int k = run.a.state.first_top(); k < run.a.state.total(); ++k) wall_force += run.a.state.p.fy[k];
  EXPECT_NEAR(wall_force, run.a.state.lx, 0.05 * run.a.state.lx);  // the load P lx, P = 1
}

TEST(Phases, SettlingRunsTheDrainedThenTheUndrainedStage) {
  RunConfig c = Small();
  RunContext none(c, Provenance{}, Options("phase_settle_none"));
  StartFresh(none);
  none.DeriveStateBounds();
  ASSERT_TRUE(Settle(none));
  EXPECT_EQ(none.a.counters.compaction_steps, 0);  // both stages 0

  c.run.settle_strain = 0.05;        // drained
  c.run.undrained_settle_time = 2.5;  // 0.05 strain at J = 0.02
  RunContext both(c, Provenance{}, Options("phase_settle_both"));
  StartFresh(both);
  both.DeriveStateBounds();
  ASSERT_TRUE(Compact(both)) << both.blow_up;
  const long compacted = both.a.counters.compaction_steps;
  ASSERT_TRUE(Settle(both)) << both.blow_up;
  const double dt = StableTimeStep(c, both.min_zeta);
  const long one_stage = static_cast<long>(std::ceil(0.05 / (c.control.J * dt)));
  EXPECT_NEAR(both.a.counters.compaction_steps - compacted, 2 * one_stage, 2);
}

TEST(Phases, ShearStopsOnTheFlagWithACheckpointOrAtMaxTime) {
  RunConfig c = Small();
  std::atomic<bool> stop{true};
  RunOptions o = Options("phase_shear_stop");
  o.stop_requested = &stop;
  RunContext run(c, Provenance{}, o);
  StartFresh(run);
  run.DeriveStateBounds();
  ASSERT_TRUE(Compact(run)) << run.blow_up;
  run.site.shearing = true;
  const ShearEnd stopped = Shear(run);
  EXPECT_EQ(stopped.termination, Termination::kInterrupted) << stopped.message;
  EXPECT_EQ(run.a.counters.step, 1024);  // the first stop test
  EXPECT_TRUE(std::filesystem::exists(o.output_dir + "/checkpoint.h5"));

  c.run.max_time = 5.0;  // 0.1 strain at J = 0.02
  RunContext capped(c, Provenance{}, Options("phase_shear_max_time"));
  StartFresh(capped);
  capped.DeriveStateBounds();
  ASSERT_TRUE(Compact(capped)) << capped.blow_up;
  capped.site.shearing = true;
  const ShearEnd end = Shear(capped);
  EXPECT_EQ(end.termination, Termination::kCompleted) << end.message;
  EXPECT_EQ(end.message, "run.max_time reached");
  EXPECT_NEAR(capped.a.counters.strain, 0.1, 1e-3);
  EXPECT_GT(capped.a.series.size(), 5u);
}

}  // namespace
}  // namespace dst
