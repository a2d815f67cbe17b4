// Physics validation against known behaviour of the model. Sizes shrink under
// DST_VALIDATION_SCALE=small (CI); the full size is the default of `ctest -L validation`.
#include <gtest/gtest.h>

#include <cmath>

#include "dst/engine/simulation.hpp"
#include "test_util.hpp"

namespace dst {
namespace {

RunConfig Steady(FrictionModel model, double J) {
  const bool small = testing::SmallScale();
  RunConfig c = testing::SmallPressureRun(J, small ? 200 : 480, small ? 16.0 : 24.0);
  c.friction.model = model;
  c.friction.mu = 1.0;
  c.run.strain = small ? 6.0 : 15.0;
  c.run.settle_strain = 1.0;
  c.run.settle_time = RunConfig{}.run.settle_time;  // the default: the gap must be steady
  c.run.undrained_settle_time = RunConfig{}.run.undrained_settle_time;
  c.run.transient = -1.0;
  c.system.excluded_layers = small ? 2.0 : 3.0;
  return c;
}

RunSummary RunSteady(const RunConfig& c, const std::string& name) {
  Provenance p;
  p.config_hash = name;
  RunOptions o;
  o.output_dir = testing::TempDir(name);
  const RunSummary s = RunSimulation(c, p, o);
  EXPECT_EQ(s.termination, Termination::kCompleted) << s.message;
  std::fprintf(stderr,
               "%s: phi %.4f±%.4f eta %.3g±%.2g mu %.3f±%.3f chi_f %.3f P %.3f±%.3f slope %.3f z %.2f "
               "(transient %.2f, %ld samples)\n",
               name.c_str(), s.phi.value, s.phi.err, s.eta.value, s.eta.err, s.mu.value, s.mu.err,
               s.chi_f.value, s.pressure.value, s.pressure.err, s.velocity_slope, s.z.value,
               s.transient_strain, s.samples);
  return s;
}

TEST(SteadyShear, CentralNormalStressEqualsPressureAndProfileIsLinear) {
  const RunSummary s = RunSteady(Steady(FrictionModel::kFrictionless, 1e-2), "steady_frictionless");
  // force balance across the band: sigma_yy = P on average (few percent, or 3 sigma)
  EXPECT_NEAR(s.pressure.value, 1.0, std::max(0.06, 3.0 * s.pressure.err));
  // the disks follow the imposed linear profile with slope gammadot
  EXPECT_NEAR(s.velocity_slope, 1.0, 0.06);
  EXPECT_GT(s.eta.value, 0.0);
  EXPECT_GT(s.z.value, 2.0);
}

// At high J the sheared packing is far more dilute than the compacted one and the
// top wall can only follow at its drag-limited speed: the band measures sigma_yy = P
// only if settling lasted long enough (run.settle_time; a short settle leaves
// sigma_yy ~ 2 P here).
TEST(SteadyShear, HighJFrictionalBandPressureEqualsP) {
  RunConfig c = Steady(FrictionModel::kConstant, 0.1);
  const RunSummary s = RunSteady(c, "steady_high_j");
  EXPECT_NEAR(s.pressure.value, 1.0, std::max(0.1, 3.0 * s.pressure.err));
}

TEST(SteadyShear, FrictionRaisesMuAndLowersPhiAtSameJ) {
  const RunSummary nf = RunSteady(Steady(FrictionModel::kFrictionless, 1e-2), "cmp_frictionless");
  const RunSummary f = RunSteady(Steady(FrictionModel::kConstant, 1e-2), "cmp_frictional");
  EXPECT_GT(f.mu.value - 3 * f.mu.err, nf.mu.value + 3 * nf.mu.err);
  EXPECT_LT(f.phi.value + 3 * f.phi.err, nf.phi.value - 3 * nf.phi.err);
  EXPECT_EQ(nf.chi_f.value, 0.0);
  EXPECT_GT(f.chi_f.value, 0.99);
}

TEST(SteadyShear, BinaryMixtureGivesChiNearNfSquared) {
  for (double nf : {0.5, 0.8}) {
    RunConfig c = Steady(FrictionModel::kBinary, 1e-2);
    c.friction.frictional_fraction = nf;
    const RunSummary s = RunSteady(c, "binary_" + std::to_string(nf));
    EXPECT_NEAR(s.chi_f.value, nf * nf, 0.08) << "N_f = " << nf;
  }
}

TEST(SteadyShear, CriticalLoadModelInterpolatesBetweenLimits) {
  RunConfig hard = Steady(FrictionModel::kCriticalLoad, 1e-2);
  hard.friction.fcl = 1e6;  // never reached: frictionless
  const RunSummary none = RunSteady(hard, "clm_inf");
  EXPECT_EQ(none.chi_f.value, 0.0);
  RunConfig mid = Steady(FrictionModel::kCriticalLoad, 1e-2);
  mid.friction.fcl = 1.0;  // f_cl ~ typical contact force: some contacts frictional
  const RunSummary some = RunSteady(mid, "clm_1");
  EXPECT_GT(some.chi_f.value, 0.02);
  EXPECT_LT(some.chi_f.value, 0.9);
}

// The measured shear is the paper's undrained model (physics version 4). On a
// 400-disk CLM scene at J = 1e-3, f_cl/(P d) = 1, an independent implementation
// of the paper's equations (drained compaction, then undrained shear) gives
// chi_f = 0.325 +- 0.007 and 0.341 +- 0.006 for two seeds (25-strain windows):
// 0.33 +- 0.01. The drained measured shear of versions <= 3 gave 0.44 on the same
// scene, which this test rejects by ~7 of its standard deviations.
TEST(PaperModel, UndrainedClmChiFAtJ1e3IsTheIndependentValue) {
  const bool small = testing::SmallScale();
  RunConfig c = testing::SmallPressureRun(1e-3, 400, 16.0);
  c.friction.model = FrictionModel::kCriticalLoad;
  c.friction.mu = 1.0;
  c.friction.fcl = 1.0;
  c.system.seed = 1;
  c.system.excluded_layers = 5.0;
  c.run.settle_strain = 0.5;
  c.run.settle_time = RunConfig{}.run.settle_time;
  c.run.undrained_settle_time = RunConfig{}.run.undrained_settle_time;
  c.run.strain = small ? 8.0 : 20.0;
  c.run.transient = -1.0;
  const RunSummary s = RunSteady(c, "paper_model_clm_1e3");
  constexpr double kIndependent = 0.333, kIndependentErr = 0.01;
  const double tolerance = 2.5 * std::hypot(kIndependentErr, s.chi_f.err);
  EXPECT_NEAR(s.chi_f.value, kIndependent, tolerance) << "chi_f " << s.chi_f.value << " +- " << s.chi_f.err;
}

}  // namespace
}  // namespace dst
