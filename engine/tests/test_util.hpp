// Shared helpers of the engine tests.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "dst/engine/config.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/engine/summary.hpp"

namespace dst::testing {

// Validation tests shrink under DST_VALIDATION_SCALE=small (CI).
inline bool SmallScale() {
  const char* s = std::getenv("DST_VALIDATION_SCALE");
  return s && std::string(s) == "small";
}

inline RunConfig SmallPressureRun(double J = 1e-2, int n = 200, double lx = 16.0) {
  RunConfig c;
  c.system.n = n;
  c.system.lx = lx;
  c.system.seed = 7;
  c.system.excluded_layers = 2.0;
  c.control.mode = ControlMode::kPressure;
  c.control.J = J;
  c.friction.model = FrictionModel::kCriticalLoad;
  c.friction.fcl = 0.1;
  c.run.strain = 3.0;
  c.run.settle_strain = 0.5;
  c.run.settle_time = 0.0;  // unit tests settle by strain only; validation sets its own
  c.run.undrained_settle_time = 0.0;
  c.run.sample_every = 0.01;
  c.run.checkpoint_every = 0.0;
  c.output.snapshot_every = 0.0;
  return c;
}

// A short pressure run (1 strain) that settles enough for the undrained shear: the
// measured shear is undrained (physics version 4), so the drained settle must bring
// the gap near its sheared value first, or the undrained start squeezes pairs past
// run.max_overlap while the gap dilates through the fluid.
inline RunConfig TinyPressureRun() {
  RunConfig c = SmallPressureRun(2e-2, 120, 12.0);
  c.run.strain = 1.0;
  c.run.settle_strain = 0.2;
  c.run.settle_time = 200.0;
  c.run.transient = 0.2;
  c.run.sample_every = 0.02;
  return c;
}

// A loose constant-volume run whose band's phi and eta decorrelate within a few
// strain, so run.target_rel_error stops it on converged errors after
// run.min_measure_time (100, 10 strain), well before run.max_time (2000, 200 strain).
inline RunConfig LooseVolumeTargetRun() {
  RunConfig c = SmallPressureRun();
  c.control.mode = ControlMode::kVolume;
  c.control.phi = 0.6;
  c.control.rate = 0.1;
  c.run.strain = 1000.0;
  c.run.target_rel_error = 0.1;
  c.run.target_phi_error = 0.01;
  c.run.min_measure_time = 100.0;
  c.run.max_time = 2000.0;
  return c;
}

// TinyPressureRun of `strain`, checkpointing every 0.25 strain (the resume, re-sort
// and continuation tests).
inline RunConfig CheckpointingRun(double strain, double snapshot_every) {
  RunConfig c = TinyPressureRun();
  c.run.strain = strain;
  c.run.checkpoint_every = 0.25;
  c.output.snapshot_every = snapshot_every;
  return c;
}

inline std::string TempDir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("dst_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

// A test run's provenance: its config hash is `hash`.
inline Provenance TestProvenance(const std::string& hash) {
  Provenance p;
  p.config_hash = hash;
  p.resolved_yaml = "test: " + hash + "\n";
  p.command_line = "engine_tests";
  return p;
}

// Two runs that must agree to the last bit (resume, threads, re-sorting, warm starts
// from either file): every estimate of the summary's one table (kSummaryEstimates,
// which the run file's writer walks too) with its error and convergence flag, and
// the rest of the summary, each failure naming the field.
inline void ExpectSameSummary(const RunSummary& a, const RunSummary& b) {
  for (const auto& f : kSummaryEstimates) {
    EXPECT_EQ((a.*f.member).value, (b.*f.member).value) << f.name;
    EXPECT_EQ((a.*f.member).err, (b.*f.member).err) << f.name;
    EXPECT_EQ((a.*f.member).converged, (b.*f.member).converged) << f.name;
  }
  EXPECT_EQ(a.velocity_slope, b.velocity_slope);
  EXPECT_EQ(a.mean_overlap, b.mean_overlap);
  EXPECT_EQ(a.max_overlap, b.max_overlap);
  EXPECT_EQ(a.phi_drift_z, b.phi_drift_z);
  EXPECT_EQ(a.eta_drift_z, b.eta_drift_z);
  EXPECT_EQ(a.transient_strain, b.transient_strain);
  EXPECT_EQ(a.strain, b.strain);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.termination, b.termination);
}

}  // namespace dst::testing
