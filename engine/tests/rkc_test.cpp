// The RKC1 stepper: coefficients against the stability polynomial, one step on a
// linear two-disk problem against that polynomial exactly, and the tangential
// spring as state (friction is on in the sheared checks of simulation_test.cpp).
#include <gtest/gtest.h>

#include <cmath>

#include "dst/engine/dynamics.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "packing.hpp"
#include "rkc.hpp"

namespace dst {
namespace {

TEST(RkcCoefficients, UndampedBoundIsTwoSSquaredAndDampingShrinksIt) {
  for (int s : {2, 4, 16, 32}) {
    const RkcCoefficients c = MakeRkc1(s, 0.0);
    EXPECT_NEAR(c.beta, 2.0 * s * s, 1e-9 * s * s) << "s = " << s;
    for (int j = 2; j <= s; ++j) EXPECT_NEAR(c.mu[j] + c.nu[j], 1.0, 1e-12);  // first order: Y_0 drops out
  }
  // eps = 2 roughly halves it (Verwer 1996: beta ~ (2 - 4 eps/3) s^2 for small eps).
  const RkcCoefficients damped = MakeRkc1(16, 2.0);
  EXPECT_GT(damped.beta, 0.9 * 256);
  EXPECT_LT(damped.beta, 1.1 * 256);
  EXPECT_THROW(MakeRkc1(0, 1.0), std::invalid_argument);
}

TEST(RkcCoefficients, StablePolynomialOnItsIntervalAndConsistentAtTheOrigin) {
  for (double eps : {0.05, 2.0}) {
    const RkcCoefficients c = MakeRkc1(16, eps);
    EXPECT_NEAR(RkcAmplification(c, 0.0), 1.0, 1e-14);
    // R(z) = 1 + z + O(z^2): first order.
    const double h = 1e-6;
    EXPECT_NEAR((RkcAmplification(c, h) - RkcAmplification(c, -h)) / (2 * h), 1.0, 1e-6);
    for (int k = 0; k <= 2000; ++k) {
      const double z = -c.beta * k / 2000.0;
      ASSERT_LE(std::abs(RkcAmplification(c, z)), 1.0 + 1e-12) << "eps " << eps << " z " << z;
    }
    EXPECT_GT(std::abs(RkcAmplification(c, -1.02 * c.beta)), 1.0) << "eps " << eps;
  }
}

// Two free disks of radii ri, rj overlapping by delta0 along x, in a cell so wide
// that nothing wraps, and force parameters for them (k_n = 2000, k_t = 1000, the
// normals stored for rkc's spring rates).
struct PressedPair {
  SystemState s;
  ForceParams fp;
};
PressedPair MakePressedPair(double ri, double rj, double delta0, FrictionModel model) {
  PressedPair pp;
  SystemState& s = pp.s;
  s.n_free = 2;
  s.lx = 1000.0;
  s.y_bottom = -500.0;
  s.y_top = 500.0;
  s.p.resize(2);
  s.p.x = {500.0, 500.0 + ri + rj - delta0};
  s.p.radius = {ri, rj};
  s.p.mu = {1.0, 1.0};
  AssignDrag(s);
  pp.fp.kn = 2000.0;
  pp.fp.kt = 1000.0;
  pp.fp.model = model;
  pp.fp.dt = 0.0;
  pp.fp.store_normals = true;
  return pp;
}

// Two frictionless free disks pressed together and no flow: the overlap obeys
// d(delta)/dt = -lambda delta, linear while they touch, so one RKC step multiplies
// it by R(-lambda dt) exactly. Only while every stage keeps the pair touching: the
// stage values are T_j(w0 + w1 z)/T_j(w0), which change sign once w0 + w1 z falls
// below cos(pi/2s) (z ~ 1.5 here), and a unilateral contact then opens inside the
// step. That nonlinearity is what the accuracy chart (results/accuracy_rkc/) bounds.
TEST(RkcStepper, OneStepOnALinearPairIsTheStabilityPolynomial) {
  for (double z : {0.3, 1.2}) {
    const double ri = 0.5, rj = 0.7, delta0 = 0.01;
    PressedPair pp = MakePressedPair(ri, rj, delta0, FrictionModel::kFrictionless);
    SystemState& s = pp.s;
    const ForceParams& fp = pp.fp;
    const double lambda = fp.kn * (1.0 / s.p.zeta[0] + 1.0 / s.p.zeta[1]);
    NeighborList list(0.3);
    list.Build(s);
    MotionParams mp;
    RkcStepper rkc(MakeRkc1(8, 2.0));
    ComputeContactForces(s, list, fp);
    ComputeVelocities(s, mp);
    rkc.BeginStep(s, list);
    std::string why;
    ASSERT_TRUE(rkc.FinishStep(s, list, fp, mp, z / lambda, 0.1, &why)) << why;
    const double delta = ri + rj - (s.p.x[1] - s.p.x[0]);
    EXPECT_NEAR(delta / delta0, RkcAmplification(rkc.coefficients(), -z), 1e-9) << "z " << z;
    EXPECT_LT(std::abs(delta), delta0) << "R " << RkcAmplification(rkc.coefficients(), -z) << " ratio " << delta / delta0;
    EXPECT_EQ(rkc.evaluations(), 8);
  }
}

// A sliding contact: the spring is part of the state, and the projection before
// each evaluation keeps it on the Coulomb cap, as the Euler kernel does.
TEST(RkcStepper, SpringOfASlidingContactStaysOnTheCoulombCap) {
  const double ri = 0.5, rj = 0.5, delta0 = 0.01;
  PressedPair pp = MakePressedPair(ri, rj, delta0, FrictionModel::kConstant);
  SystemState& s = pp.s;
  ForceParams& fp = pp.fp;
  fp.mu = 0.5;
  NeighborList list(0.3);
  list.Build(s);
  ASSERT_EQ(list.size(), 1u);
  list.xi_y[0] = 1.0;  // far past the cap mu f_n / k_t = 0.5 * 20 / 1000
  MotionParams mp;
  RkcStepper rkc(MakeRkc1(4, 2.0));
  ComputeContactForces(s, list, fp);
  const double fn0 = fp.kn * delta0;
  EXPECT_NEAR(std::abs(list.xi_y[0]) * fp.kt, fp.mu * fn0, 1e-10);  // projected onto the cap
  ComputeVelocities(s, mp);
  rkc.BeginStep(s, list);
  std::string why;
  const double lambda = fp.kn * (1.0 / s.p.zeta[0] + 1.0 / s.p.zeta[1]);
  ASSERT_TRUE(rkc.FinishStep(s, list, fp, mp, 0.2 / lambda, 0.1, &why)) << why;
  ComputeContactForces(s, list, fp);
  const double delta = ri + rj - std::hypot(s.p.x[1] - s.p.x[0], s.p.y[1] - s.p.y[0]);
  ASSERT_GT(delta, 0.0);
  EXPECT_LE(std::hypot(list.xi_x[0], list.xi_y[0]) * fp.kt, fp.mu * fp.kn * delta * (1 + 1e-12));
}

// The fast spring-rate pass reads the normals the force pass stored; it must give
// the bits the geometric reference gives, on a squeezed random packing with
// velocities from the force balance (touching, open and wall pairs).
TEST(RkcStepper, SpringRatesFromStoredNormalsEqualTheGeometricReference) {
  RunConfig c;
  c.system.n = 150;
  c.system.lx = 12.0;
  c.system.seed = 11;
  SystemState s = CreateRandomPacking(c, 0.5);
  for (int k = 0; k < s.total(); ++k)
    if (s.p.kind[k] != ParticleKind::kBottomWall) s.p.y[k] = s.y_bottom + 0.62 * (s.p.y[k] - s.y_bottom);
  s.y_top = s.y_bottom + 0.62 * (s.y_top - s.y_bottom);
  NeighborList list(0.3);
  list.Build(s);
  ForceParams fp;
  fp.kn = 2000.0;
  fp.kt = 1000.0;
  fp.model = FrictionModel::kConstant;
  fp.dt = 0.0;
  fp.keep_pair_forces = false;
  fp.store_normals = true;
  const ForceStats st = ComputeContactForces(s, list, fp);
  ASSERT_GT(st.touching, 50);
  MotionParams mp;
  mp.gammadot = 1e-3;
  ComputeVelocities(s, mp);
  std::vector<double> fx, fy, gx, gy;
  TangentialSpringRates(s, list, &fx, &fy);
  TangentialSpringRatesFromGeometry(s, list, &gx, &gy);
  ASSERT_EQ(fx.size(), list.size());
  long nonzero = 0;
  for (std::size_t k = 0; k < list.size(); ++k) {
    ASSERT_EQ(fx[k], gx[k]) << "pair " << k;
    ASSERT_EQ(fy[k], gy[k]) << "pair " << k;
    nonzero += (fx[k] != 0.0 || fy[k] != 0.0) ? 1 : 0;
  }
  EXPECT_GT(nonzero, 50);
  // That pass visited the touching pairs the one-thread kernel gathered. After a
  // pass that stores pair forces (measurement steps, threads) nothing is gathered
  // in one run, and the rates come from the branch on every pair: the same bits.
  ASSERT_GE(list.touch_count, 50);
  fp.keep_pair_forces = true;
  ComputeContactForces(s, list, fp);
  ASSERT_EQ(list.touch_count, -1);
  std::vector<double> hx, hy;
  TangentialSpringRates(s, list, &hx, &hy);
  EXPECT_EQ(hx, fx);
  EXPECT_EQ(hy, fy);
}

}  // namespace
}  // namespace dst
