#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "dst/engine/contact_law.hpp"
#include "dst/engine/dynamics.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "packing.hpp"
#include "reference_model.hpp"
#include "test_util.hpp"

namespace dst {
namespace {

// Free disks only, in a cell so wide that nothing wraps.
SystemState FreeDisks(const std::vector<double>& x, const std::vector<double>& y,
                      const std::vector<double>& r) {
  SystemState s;
  s.n_free = static_cast<int>(x.size());
  s.lx = 1000.0;
  s.y_bottom = -500.0;
  s.y_top = 500.0;
  s.p.resize(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    s.p.x[k] = x[k];
    s.p.y[k] = y[k];
    s.p.radius[k] = r[k];
    s.p.mu[k] = 1.0;
  }
  AssignDrag(s);
  return s;
}

TEST(TwoDisks, OverlapRelaxesAtRateSetByStiffnessAndDrags) {
  // Overdamped pair: d(delta)/dt = -k_n (1/zeta_i + 1/zeta_j) delta, and explicit
  // Euler multiplies the overlap by exactly (1 - dt k_n (1/zeta_i + 1/zeta_j)).
  const double ri = 0.5, rj = 0.7, delta0 = 0.01;
  SystemState s = FreeDisks({500.0, 500.0 + ri + rj - delta0}, {0.0, 0.0}, {ri, rj});
  ForceParams fp;
  fp.kn = 2000.0;
  fp.kt = 1000.0;
  fp.model = FrictionModel::kFrictionless;
  const double rate = fp.kn * (1.0 / s.p.zeta[0] + 1.0 / s.p.zeta[1]);
  const double dt = 0.05 / rate;
  fp.dt = dt;
  NeighborList list(0.3);
  list.Build(s);
  MotionParams mp;
  const int steps = 200;
  for (int k = 0; k < steps; ++k) {
    ComputeContactForces(s, list, fp);
    AdvanceEuler(s, mp, dt);
  }
  const double delta = ri + rj - (s.p.x[1] - s.p.x[0]);
  EXPECT_NEAR(delta, delta0 * std::pow(1.0 - dt * rate, steps), 1e-13);
  // and the continuous solution within the O(dt) error of Euler
  EXPECT_NEAR(std::log(delta / delta0) / (dt * steps), -rate, 0.03 * rate);
  // momentum: the pair's drag-weighted displacement is conserved (equal, opposite forces)
  EXPECT_NEAR(s.p.zeta[0] * (s.p.x[0] - 500.0) + s.p.zeta[1] * (s.p.x[1] - (500.0 + ri + rj - delta0)),
              0.0, 1e-9);  // positions near x = 500 carry ~1e-13 rounding
}

SystemState RandomSheared(FrictionModel model, std::uint64_t seed, int n = 120, double lx = 12.0) {
  RunConfig c = testing::SmallPressureRun(1e-2, n, lx);
  c.friction.model = model;
  c.friction.frictional_fraction = 0.5;
  c.system.seed = seed;
  SystemState s = CreateRandomPacking(c, 0.5);
  // Squeeze the loose packing towards the bottom wall so many disks overlap.
  const double squeeze = 0.62;
  for (int k = 0; k < s.total(); ++k) {
    if (s.p.kind[k] == ParticleKind::kBottomWall) continue;
    s.p.y[k] = s.y_bottom + squeeze * (s.p.y[k] - s.y_bottom);
  }
  s.y_top = s.y_bottom + squeeze * (s.y_top - s.y_bottom);
  // random velocities so that tangential springs load in every direction
  std::mt19937_64 rng(seed);
  for (int k = 0; k < s.n_free; ++k) {
    s.p.vx[k] = 0.05 * (Uniform01(rng) - 0.5);
    s.p.vy[k] = 0.05 * (Uniform01(rng) - 0.5);
    s.p.omega[k] = 0.1 * (Uniform01(rng) - 0.5);
  }
  return s;
}

// Stiff contacts at a stable step and a sheared, pressure-loaded cell.
std::pair<ForceParams, MotionParams> ShearedStepping(FrictionModel model, const SystemState& s) {
  ForceParams fp;
  fp.kn = 2000.0;
  fp.kt = 1000.0;
  fp.model = model;
  fp.mu = 1.0;
  fp.critical_load = 0.5;
  double zmin = 1e300;
  for (int k = 0; k < s.n_free; ++k) zmin = std::min(zmin, s.p.zeta[k]);
  fp.dt = 0.4 * zmin / fp.kn;
  MotionParams mp;
  mp.gammadot = 0.05;
  mp.wall = WallMotion::kPressureLoad;
  mp.load = 0.2 * s.lx;
  mp.zeta_wall = 100.0;
  return {fp, mp};
}

class FastVsReference : public ::testing::TestWithParam<FrictionModel> {};

TEST_P(FastVsReference, SameTrajectoryOverManySteps) {
  SystemState fast = RandomSheared(GetParam(), 3);
  SystemState ref = fast;
  const auto [fp, mp] = ShearedStepping(GetParam(), fast);
  NeighborList list(0.3);
  ReferenceModel reference(fp);
  long touching = 0;
  for (int step = 0; step < 400; ++step) {
    if (list.NeedsRebuild(fast)) list.Build(fast);
    touching = ComputeContactForces(fast, list, fp).touching;
    reference.ComputeForces(ref);
    for (int k = 0; k < fast.total(); ++k) {
      ASSERT_NEAR(fast.p.fx[k], ref.p.fx[k], 1e-9) << "step " << step << " particle " << k;
      ASSERT_NEAR(fast.p.fy[k], ref.p.fy[k], 1e-9) << "step " << step << " particle " << k;
      ASSERT_NEAR(fast.p.torque[k], ref.p.torque[k], 1e-9) << "step " << step << " particle " << k;
    }
    AdvanceEuler(fast, mp, fp.dt);
    AdvanceEuler(ref, mp, fp.dt);
  }
  EXPECT_GT(touching, fast.n_free / 2);  // the comparison exercised real contacts
  for (int k = 0; k < fast.total(); ++k) EXPECT_NEAR(fast.p.x[k], ref.p.x[k], 1e-9);
}

// The fused kernel (forces added to the disks inside the pair loop, nothing stored
// per pair) and the storing kernel + serial scatter must agree bit for bit, or a
// run's result would depend on which steps happened to measure.
class FusedVsStored : public ::testing::TestWithParam<FrictionModel> {};

TEST_P(FusedVsStored, BitwiseSameForcesHistoryAndStats) {
  SystemState fused = RandomSheared(GetParam(), 5);
  SystemState stored = fused;
  const auto [fp, mp] = ShearedStepping(GetParam(), fused);
  ForceParams light = fp;
  light.keep_pair_forces = false;
  NeighborList list_f(0.3), list_s(0.3);
  long touching = 0;
  for (int step = 0; step < 300; ++step) {
    if (list_f.NeedsRebuild(fused)) list_f.Build(fused);
    if (list_s.NeedsRebuild(stored)) list_s.Build(stored);
    const ForceStats a = ComputeContactForces(fused, list_f, light);
    const ForceStats b = ComputeContactForces(stored, list_s, fp);
    ASSERT_EQ(a.max_rel_overlap, b.max_rel_overlap) << "step " << step;
    ASSERT_EQ(a.sum_overlap, b.sum_overlap) << "step " << step;
    ASSERT_EQ(a.touching, b.touching) << "step " << step;
    touching = a.touching;
    ASSERT_EQ(list_f.xi_x, list_s.xi_x) << "step " << step;
    ASSERT_EQ(list_f.xi_y, list_s.xi_y) << "step " << step;
    for (int k = 0; k < fused.total(); ++k) {
      ASSERT_EQ(fused.p.fx[k], stored.p.fx[k]) << "step " << step << " particle " << k;
      ASSERT_EQ(fused.p.fy[k], stored.p.fy[k]) << "step " << step << " particle " << k;
      ASSERT_EQ(fused.p.torque[k], stored.p.torque[k]) << "step " << step << " particle " << k;
    }
    AdvanceEuler(fused, mp, fp.dt);
    AdvanceEuler(stored, mp, fp.dt);
  }
  EXPECT_GT(touching, fused.n_free / 2);
}

// The same over a pair list of many of the force pass's blocks (dynamics.cpp), with
// rkc's normals stored: the fused one-thread kernel, the storing one, and the
// storing one on two threads (each range blocked on its own) give the same bits.
TEST_P(FusedVsStored, SameBitsOverManyBlocksForEveryThreadCount) {
  SystemState fused = RandomSheared(GetParam(), 9, 2048, 12.0 * 2048.0 / 120.0);
  SystemState stored = fused, threaded = fused;
  auto [fp, mp] = ShearedStepping(GetParam(), fused);
  fp.store_normals = true;
  ForceParams light = fp, two = fp;
  light.keep_pair_forces = false;
  two.threads = 2;
  NeighborList list_f(0.3), list_s(0.3), list_t(0.3);
  long touching = 0;
  for (int step = 0; step < 20; ++step) {
    if (list_f.NeedsRebuild(fused)) list_f.Build(fused);
    if (list_s.NeedsRebuild(stored)) list_s.Build(stored);
    if (list_t.NeedsRebuild(threaded)) list_t.Build(threaded);
    const ForceStats a = ComputeContactForces(fused, list_f, light);
    const ForceStats b = ComputeContactForces(stored, list_s, fp);
    const ForceStats t = ComputeContactForces(threaded, list_t, two);
    for (const ForceStats* other : {&b, &t}) {
      ASSERT_EQ(a.max_rel_overlap, other->max_rel_overlap) << "step " << step;
      ASSERT_EQ(a.sum_overlap, other->sum_overlap) << "step " << step;
      ASSERT_EQ(a.touching, other->touching) << "step " << step;
    }
    touching = a.touching;
    for (const NeighborList* other : {&list_s, &list_t}) {
      ASSERT_EQ(list_f.xi_x, other->xi_x) << "step " << step;
      ASSERT_EQ(list_f.xi_y, other->xi_y) << "step " << step;
      ASSERT_EQ(list_f.normal_x, other->normal_x) << "step " << step;
      ASSERT_EQ(list_f.normal_y, other->normal_y) << "step " << step;
    }
    for (const SystemState* other : {&stored, &threaded})
      for (int k = 0; k < fused.total(); ++k) {
        ASSERT_EQ(fused.p.fx[k], other->p.fx[k]) << "step " << step << " particle " << k;
        ASSERT_EQ(fused.p.fy[k], other->p.fy[k]) << "step " << step << " particle " << k;
        ASSERT_EQ(fused.p.torque[k], other->p.torque[k]) << "step " << step << " particle " << k;
      }
    AdvanceEuler(fused, mp, fp.dt);
    AdvanceEuler(stored, mp, fp.dt);
    AdvanceEuler(threaded, mp, fp.dt);
  }
  EXPECT_GT(list_f.size(), 4u * 512u);  // several of the kernel's blocks of pairs
  EXPECT_GT(touching, fused.n_free / 2);
}

// Every row of the registration table: a new rule is covered without an edit here.
std::vector<FrictionModel> EveryFrictionRule() {
  std::vector<FrictionModel> models;
  for (const auto& e : contact::kFrictionRules) models.push_back(e.model);
  return models;
}

INSTANTIATE_TEST_SUITE_P(AllRules, FusedVsStored, ::testing::ValuesIn(EveryFrictionRule()));

INSTANTIATE_TEST_SUITE_P(AllRules, FastVsReference, ::testing::ValuesIn(EveryFrictionRule()));

TEST(Objectivity, RigidlyRotatedPairGivesRotatedForces) {
  const double a = 0.7, c = std::cos(a), s_ = std::sin(a);
  auto rot = [&](double x, double y) { return std::make_pair(c * x - s_ * y, s_ * x + c * y); };
  // pair with overlap, relative sliding and spin, loaded over several steps
  auto run = [&](bool rotated) {
    double x1 = 0.9, y1 = 0.2, vx0 = 0.01, vy0 = 0.0, vx1 = -0.02, vy1 = 0.005;
    if (rotated) {
      std::tie(x1, y1) = rot(x1, y1);
      std::tie(vx0, vy0) = rot(vx0, vy0);
      std::tie(vx1, vy1) = rot(vx1, vy1);
    }
    SystemState s = FreeDisks({500.0, 500.0 + x1}, {0.0, y1}, {0.5, 0.45});
    s.p.vx = {vx0, vx1};
    s.p.vy = {vy0, vy1};
    s.p.omega = {0.03, -0.01};
    ForceParams fp;
    fp.kn = 100.0;
    fp.kt = 50.0;
    fp.model = FrictionModel::kConstant;
    fp.mu = 0.5;
    fp.dt = 0.01;
    NeighborList list(0.3);
    list.Build(s);
    for (int k = 0; k < 20; ++k) ComputeContactForces(s, list, fp);  // history builds up
    return s;
  };
  const SystemState plain = run(false), turned = run(true);
  for (int k = 0; k < 2; ++k) {
    auto [fx, fy] = rot(plain.p.fx[k], plain.p.fy[k]);
    // relative 1e-11: rounding of positions near x = 500 after rotation
    EXPECT_NEAR(turned.p.fx[k], fx, 1e-11);
    EXPECT_NEAR(turned.p.fy[k], fy, 1e-11);
    EXPECT_NEAR(turned.p.torque[k], plain.p.torque[k], 1e-11);
  }
  EXPECT_GT(std::hypot(plain.p.fx[0], plain.p.fy[0]), 0.0);
}

TEST(WallContacts, FrictionFollowsTheRuleOfTheFreeDisk) {
  // One free disk pressed on a bottom wall disk and sliding: the same contact code
  // serves wall contacts. Binary: frictional iff the free disk is frictional
  // (walls have mu_i = mu). CLM: frictional iff f_n > f_cl. Frictionless: never.
  struct Case { FrictionModel model; double mu_free; double critical_load; bool frictional; };
  const Case cases[] = {{FrictionModel::kBinary, 1.0, 0.0, true},
                        {FrictionModel::kBinary, 0.0, 0.0, false},
                        {FrictionModel::kCriticalLoad, 1.0, 0.1, true},
                        {FrictionModel::kCriticalLoad, 1.0, 1e3, false},
                        {FrictionModel::kCriticalLoadShifted, 1.0, 0.1, true},
                        {FrictionModel::kCriticalLoadShifted, 1.0, 1e3, false},
                        {FrictionModel::kFrictionless, 1.0, 0.0, false},
                        {FrictionModel::kConstant, 1.0, 0.0, true}};
  for (const Case& cs : cases) {
    SystemState s;
    s.n_free = 1;
    s.n_bottom = 1;
    s.lx = 100.0;
    s.y_bottom = 0.0;
    s.y_top = 50.0;
    s.p.resize(2);
    s.p.x = {50.0, 50.0};
    s.p.y = {0.99, 0.0};
    s.p.radius = {0.5, 0.5};
    s.p.kind = {ParticleKind::kFree, ParticleKind::kBottomWall};
    s.p.mu = {cs.mu_free, 1.0};
    s.p.vx = {0.1, 0.0};
    AssignDrag(s);
    ForceParams fp;
    fp.kn = 2000.0;
    fp.kt = 1000.0;
    fp.model = cs.model;
    fp.mu = 1.0;
    fp.critical_load = cs.critical_load;
    fp.dt = 1e-3;
    NeighborList list(0.3);
    list.Build(s);
    ASSERT_EQ(list.size(), 1u);
    ComputeContactForces(s, list, fp);
    EXPECT_EQ(list.forces.mu[0] > 0.0, cs.frictional) << ToString(cs.model);
    EXPECT_EQ(std::abs(s.p.fx[0]) > 0.0, cs.frictional) << ToString(cs.model);
  }
}

}  // namespace
}  // namespace dst
