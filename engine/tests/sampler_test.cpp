// The sampler and its stop rule on hand-made series.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "dst/engine/dynamics.hpp"
#include "packing.hpp"
#include "sampler.hpp"
#include "test_util.hpp"

namespace dst {
namespace {

// n samples every 0.1 strain: eta ~ N(10, 1), phi ~ N(0.8, 0.001) plus phi_drift
// per sample, pressure and chi_f noise too (the transient detection reads them).
Series WhiteNoiseSeries(int n, double phi_drift = 0.0) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> unit(0.0, 1.0);
  Series se;
  for (int k = 0; k < n; ++k) {
    se.step.push_back(k);
    se.time.push_back(k);
    se.strain.push_back(0.1 * k);
    se.values["eta"].push_back(10.0 + unit(rng));
    se.values["phi"].push_back(0.8 + 0.001 * unit(rng) + phi_drift * k);
    se.values["chi_f"].push_back(0.5 + 0.01 * unit(rng));
    se.values["pressure"].push_back(1.0 + 0.1 * unit(rng));
  }
  return se;
}

TEST(Sampler, TransientAtRunTransientOrDetected) {
  Series se = WhiteNoiseSeries(400);
  EXPECT_EQ(TransientSamples(se, 0.0), 0u);
  EXPECT_EQ(TransientSamples(se, 0.25), 3u);  // the first sample at strain >= 0.25
  EXPECT_EQ(TransientSamples(se, 1e9), se.size());
  // A relaxation at the start of phi is cut by the detection.
  for (int k = 0; k < 100; ++k) se.values["phi"][k] -= 0.05 * std::exp(-k / 20.0);
  EXPECT_GT(TransientSamples(se, -1.0), 20u);
}

TEST(Sampler, SteadyEstimatesStartAtTheFirstSample) {
  Series se;
  se.values["a"] = {100.0, 1.0, 2.0, 3.0};
  se.values["b"] = {1.0, 2.0, 2.0, 2.0};
  EXPECT_DOUBLE_EQ(SteadyEstimate(se, "a", 1).value, 2.0);
  EXPECT_DOUBLE_EQ(SteadyRatio(se, "a", "b", 1).value, 1.0);  // ratio of means, not mean of ratios
  EXPECT_DOUBLE_EQ(SteadyEstimate(se, "a", 0).value, 26.5);
}

TEST(Sampler, StrainCapIsMaxTimeWhenSooner) {
  RunSettings run;
  run.strain = 100.0;
  run.max_time = 0.0;
  EXPECT_DOUBLE_EQ(ShearStrainCap(run, 0.1), 100.0);
  run.max_time = 200.0;
  EXPECT_DOUBLE_EQ(ShearStrainCap(run, 0.1), 20.0);
  EXPECT_DOUBLE_EQ(ShearStrainCap(run, 1.0), 100.0);
}

TEST(Sampler, TargetStopNeedsConvergedErrorsMeasureTimeAndNoDrift) {
  RunSettings run;
  run.transient = 0.0;
  run.target_rel_error = 0.05;
  run.target_phi_error = 0.001;
  run.min_measure_time = 0.0;
  const Series steady = WhiteNoiseSeries(4000);
  const double strain = steady.strain.back();
  const auto reached = TargetErrorReached(run, steady, strain, 1.0);
  ASSERT_TRUE(reached.has_value());
  EXPECT_NE(reached->find("halves agree"), std::string::npos) << *reached;
  // Not before run.min_measure_time of averaging (strain 400 at gammadot 1).
  run.min_measure_time = 500.0;
  EXPECT_FALSE(TargetErrorReached(run, steady, strain, 1.0).has_value());
  run.min_measure_time = 0.0;
  // Not while phi drifts (the halves disagree), though its error is small.
  EXPECT_FALSE(TargetErrorReached(run, WhiteNoiseSeries(4000, 1e-6), strain, 1.0).has_value());
  // Not on a series too short for the errors to converge.
  EXPECT_FALSE(TargetErrorReached(run, WhiteNoiseSeries(20), 2.0, 1.0).has_value());
}

// A random packing of c with its list built and every pair's force stored, as
// RecordSample needs them.
void PrepareSampledScene(const RunConfig& c, RunArchive* a, NeighborList* list) {
  a->state = CreateRandomPacking(c);
  list->Build(a->state);
  ForceParams fp;
  fp.kn = c.contact.kn;
  fp.keep_pair_forces = true;
  ComputeContactForces(a->state, *list, fp);
}

TEST(Sampler, RecordSampleAppendsEveryObservableAndTheProfile) {
  const RunConfig c = testing::SmallPressureRun(1e-2, 60, 8.0);
  RunArchive a;
  NeighborList list(0.3);
  PrepareSampledScene(c, &a, &list);
  a.counters.step = 5;
  a.counters.strain = 0.5;
  RecordSample(&a, list, c, DeriveUnits(c));
  RecordSample(&a, list, c, DeriveUnits(c));
  ASSERT_EQ(a.series.size(), 2u);
  EXPECT_EQ(a.series.step[1], 5);
  EXPECT_EQ(a.series.strain[1], 0.5);
  EXPECT_EQ(a.series.values.size(), std::size(kObservables));
  for (const char* name : kObservables) EXPECT_EQ(a.series.values.at(name).size(), 2u) << name;
  EXPECT_EQ(a.velocity_profile_sum.size(), static_cast<std::size_t>(c.output.velocity_bins));
}

// The profile is kept per block of kSamplesPerProfileBlock samples as well as over
// every sample: the blocks together are the all-sample profile (same counts; sums
// equal up to the order of additions), and each starts at a multiple of the block.
TEST(Sampler, VelocityProfileBlocksAddUpToTheAllSampleProfile) {
  const RunConfig c = testing::SmallPressureRun(1e-2, 60, 8.0);
  RunArchive a;
  NeighborList list(0.3);
  PrepareSampledScene(c, &a, &list);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> unit(0.0, 1.0);
  const std::size_t samples = 2 * kSamplesPerProfileBlock + 7;
  for (std::size_t k = 0; k < samples; ++k) {
    for (int i = 0; i < a.state.n_free; ++i) a.state.p.vx[i] = unit(rng);  // another velocity field per sample
    RecordSample(&a, list, c, DeriveUnits(c));
  }
  const VelocityProfileBlocks& blocks = a.velocity_profile_blocks;
  const auto bins = static_cast<std::size_t>(c.output.velocity_bins);
  ASSERT_EQ(blocks.first_sample,
            (std::vector<long long>{0, static_cast<long long>(kSamplesPerProfileBlock),
                                    static_cast<long long>(2 * kSamplesPerProfileBlock)}));
  ASSERT_EQ(blocks.sum.size(), 3 * bins);
  ASSERT_EQ(blocks.count.size(), 3 * bins);
  for (std::size_t b = 0; b < bins; ++b) {
    double sum = 0.0, count = 0.0;
    for (std::size_t k = 0; k < 3; ++k) {
      sum += blocks.sum[k * bins + b];
      count += blocks.count[k * bins + b];
    }
    EXPECT_EQ(count, a.velocity_profile_count[b]) << b;
    EXPECT_NEAR(sum, a.velocity_profile_sum[b], 1e-9 * (1.0 + std::abs(sum))) << b;
  }
  double last_block_count = 0.0;
  for (std::size_t b = 0; b < bins; ++b) last_block_count += blocks.count[2 * bins + b];
  EXPECT_EQ(last_block_count, 7.0 * a.state.n_free) << "7 samples in the last block";
}

}  // namespace
}  // namespace dst
