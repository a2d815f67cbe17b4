// The blow-up messages, from hand-set facts: each names the place and the cause.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "diagnostics.hpp"
#include "packing.hpp"
#include "test_util.hpp"

namespace dst {
namespace {

bool Has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(FaultSite, NamesTheShearStepOrThePhaseStep) {
  LoopCounters c;
  c.step = 42;
  c.strain = 0.5;
  FaultSite site;
  site.phase_steps = 7;
  site.phase_strain = 0.25;
  EXPECT_EQ(site.Where(c), "at step 7 of this phase (strain 0.25 into it)");
  EXPECT_TRUE(Has(site.BoundName(0.3), "the bound before shearing, 3 x run.max_overlap up to 0.5"));
  RunSettings run;
  run.max_overlap = 0.05;
  EXPECT_DOUBLE_EQ(site.OverlapBound(run), TransientOverlapBound(run));
  site.shearing = true;
  EXPECT_EQ(site.Where(c), "at step 42, strain 0.5");
  EXPECT_EQ(site.BoundName(0.05), "run.max_overlap = 0.05");
  EXPECT_DOUBLE_EQ(site.OverlapBound(run), 0.05);
}

TEST(OverlapFaultMessage, NamesTheCause) {
  RunConfig c = testing::SmallPressureRun();
  FaultSite site;
  site.shearing = true;
  LoopCounters counters;
  OverlapFault f;
  f.overlap = 0.2;
  f.bound = 0.1;
  f.worst_i = 3;
  f.worst_j = 9;
  // A stable step that oscillates: the time step.
  f.previous_overlap = 0.05;
  std::string m = OverlapFaultMessage(f, c, DeriveUnits(c), site, counters);
  EXPECT_TRUE(Has(m, "between disks 3 and 9 exceeds run.max_overlap = 0.1 at step 0")) << m;
  EXPECT_TRUE(Has(m, "lower run.dt_factor")) << m;
  // A smooth rise: the load, not the step.
  f.previous_overlap = 0.1999;
  m = OverlapFaultMessage(f, c, DeriveUnits(c), site, counters);
  EXPECT_TRUE(Has(m, "rose smoothly")) << m;
  // A stiffness small against the viscous force: the shear rate.
  c.control.J = 5.0;
  m = OverlapFaultMessage(f, c, DeriveUnits(c), site, counters);
  EXPECT_TRUE(Has(m, "shear rate is too high")) << m;
}

TEST(ParticleFault, FindsNonFiniteEscapedAndLiftedOffStates) {
  const RunConfig c = testing::SmallPressureRun(1e-2, 60, 8.0);
  const SystemState fine = CreateRandomPacking(c);
  const FaultSite site;
  const LoopCounters counters;
  const double liftoff = 1e9;
  EXPECT_EQ(ParticleFault(fine, liftoff, c, site, counters), "");

  SystemState s = fine;
  s.p.x[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(Has(ParticleFault(s, liftoff, c, site, counters), "disk 4 has a non-finite position"));
  s = fine;
  s.p.y[5] = s.y_bottom - s.wall_radius_bottom - 1.0;
  EXPECT_TRUE(Has(ParticleFault(s, liftoff, c, site, counters), "disk 5 escaped through the bottom wall"));
  s = fine;
  s.y_top = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(Has(ParticleFault(s, liftoff, c, site, counters), "the top wall position became inf"));
  EXPECT_TRUE(Has(ParticleFault(fine, 0.5 * fine.gap(), c, site, counters), "the top wall lifted off"));
}

}  // namespace
}  // namespace dst
