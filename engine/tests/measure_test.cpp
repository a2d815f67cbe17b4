#include <gtest/gtest.h>

#include <cmath>

#include "dst/engine/dynamics.hpp"
#include "measure.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "packing.hpp"

namespace dst {
namespace {

// Three free disks on a line, 0-1 pressed hard (overlap 0.02), 1-2 lightly (0.005),
// between walls far away so the band holds every contact point.
SystemState ChainOfThree() {
  SystemState s;
  s.n_free = 3;
  s.lx = 100.0;
  s.y_bottom = -50.0;
  s.y_top = 50.0;
  s.p.resize(3);
  s.p.x = {10.0, 10.98, 11.975};
  s.p.y = {0.0, 0.0, 0.0};
  s.p.radius = {0.5, 0.5, 0.5};
  s.p.mu = {1.0, 1.0, 1.0};
  AssignDrag(s);
  return s;
}

// The band sample of s after one force evaluation under fp (the band holds every
// contact point: no excluded layers, walls far away).
BandSample MeasureAfterForces(SystemState s, const ForceParams& fp) {
  NeighborList list(0.3);
  list.Build(s);
  ComputeContactForces(s, list, fp);
  return MeasureBand(s, list, fp.kn, 0.0);
}

TEST(MeasureBand, ChiFCountsContactsAndChiFForceWeighsThemByNormalForce) {
  // CLM with f_cl between the two normal forces (k_n 2000: f_n = 40 and 10): only
  // the strong contact is frictional, so chi_f = 1/2 and chi_f_force = 40/50.
  for (const double critical_load : {20.0, 5.0, 100.0}) {
    ForceParams fp;
    fp.kn = 2000.0;
    fp.kt = 1000.0;
    fp.model = FrictionModel::kCriticalLoad;
    fp.mu = 1.0;
    fp.critical_load = critical_load;
    fp.dt = 1e-3;
    const BandSample b = MeasureAfterForces(ChainOfThree(), fp);
    ASSERT_EQ(b.contacts, 2);
    const double strong = 2000.0 * 0.02, weak = 2000.0 * 0.005;
    if (critical_load == 20.0) {
      EXPECT_DOUBLE_EQ(b.chi_f, 0.5);
      EXPECT_NEAR(b.chi_f_force, strong / (strong + weak), 1e-9);
    } else if (critical_load == 5.0) {  // both frictional
      EXPECT_DOUBLE_EQ(b.chi_f, 1.0);
      EXPECT_DOUBLE_EQ(b.chi_f_force, 1.0);
    } else {  // neither
      EXPECT_DOUBLE_EQ(b.chi_f, 0.0);
      EXPECT_DOUBLE_EQ(b.chi_f_force, 0.0);
    }
  }
}

TEST(MeasureBand, BinaryMixWeighsTheFrictionalPairByItsForce) {
  // Binary: disk 2 is frictionless, so only the pair 0-1 is frictional. With the
  // light contact frictional instead (disk 0 frictionless) the weight flips.
  for (const int frictionless : {2, 0}) {
    SystemState s = ChainOfThree();
    s.p.mu[frictionless] = 0.0;
    ForceParams fp;
    fp.model = FrictionModel::kBinary;
    fp.mu = 1.0;
    fp.dt = 1e-3;
    const BandSample b = MeasureAfterForces(s, fp);
    EXPECT_DOUBLE_EQ(b.chi_f, 0.5);
    const double strong = 0.02, weak = 0.005;
    EXPECT_NEAR(b.chi_f_force, (frictionless == 2 ? strong : weak) / (strong + weak), 1e-9);
  }
}

}  // namespace
}  // namespace dst
