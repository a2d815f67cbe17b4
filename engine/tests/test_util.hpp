// Shared helpers of the engine tests.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "dst/engine/config.hpp"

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

inline std::string TempDir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("dst_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace dst::testing
