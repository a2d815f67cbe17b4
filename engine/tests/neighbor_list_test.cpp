#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "dst/engine/dynamics.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "packing.hpp"
#include "test_util.hpp"

namespace dst {
namespace {

std::vector<std::pair<int, int>> ListPairs(const NeighborList& list) {
  std::vector<std::pair<int, int>> v;
  for (std::size_t k = 0; k < list.size(); ++k) v.emplace_back(list.pi[k], list.pj[k]);
  return v;
}

// Steps the state, rebuilding the list when it asks, and fails the test at the
// first step where a pair within reach (no skin) is missing from the list.
// Returns the number of rebuilds.
int ShearCheckingNoContactIsMissed(SystemState& s, NeighborList& list, const MotionParams& mp,
                                   const ForceParams& fp, double dt, int steps) {
  int rebuilds = 0;
  for (int step = 0; step < steps; ++step) {
    if (list.NeedsRebuild(s)) {
      list.Build(s);
      ++rebuilds;
    }
    const auto listed = ListPairs(list);
    for (auto pr : NeighborList::BruteForcePairs(s, 0.0)) {
      EXPECT_TRUE(std::binary_search(listed.begin(), listed.end(), pr))
          << "step " << step << " pair " << pr.first << "," << pr.second;
      if (::testing::Test::HasFailure()) return rebuilds;
    }
    ComputeContactForces(s, list, fp);
    AdvanceEuler(s, mp, dt);
  }
  return rebuilds;
}

TEST(NeighborList, CellListEqualsBruteForce) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    for (double lx : {6.0, 16.0, 31.5}) {
      RunConfig c = testing::SmallPressureRun(1e-2, static_cast<int>(lx * 12), lx);
      c.system.seed = seed;
      SystemState s = CreateRandomPacking(c, 0.5);
      std::mt19937_64 rng(seed);
      for (int k = 0; k < s.n_free; ++k) s.p.x[k] = std::fmod(s.p.x[k] + 0.01 * k, s.lx);
      NeighborList list(0.3);
      list.Build(s);
      const auto brute = NeighborList::BruteForcePairs(s, 0.3);
      EXPECT_EQ(ListPairs(list), brute) << "seed " << seed << " lx " << lx;
      EXPECT_TRUE(std::is_sorted(brute.begin(), brute.end()));
      // free-wall pairs are present, wall-wall pairs are not
      bool has_wall_pair = false;
      for (auto [i, j] : brute) {
        ASSERT_FALSE(s.p.kind[i] != ParticleKind::kFree && s.p.kind[j] != ParticleKind::kFree);
        has_wall_pair |= s.p.kind[j] != ParticleKind::kFree;
      }
      EXPECT_TRUE(has_wall_pair);
    }
  }
}

TEST(NeighborList, HistoryIsCarriedAcrossRebuilds) {
  RunConfig c = testing::SmallPressureRun();
  SystemState s = CreateRandomPacking(c, 0.5);
  NeighborList list(0.3);
  list.Build(s);
  ASSERT_GT(list.size(), 10u);
  for (std::size_t k = 0; k < list.size(); ++k) {
    list.xi_x[k] = 1.0 + list.pi[k];
    list.xi_y[k] = 2.0 + list.pj[k];
  }
  const auto before = ListPairs(list);
  // move one disk far away: its pairs vanish, all others keep their history
  s.p.y[0] += 3.0;
  list.Build(s);
  for (std::size_t k = 0; k < list.size(); ++k) {
    const bool existed = std::binary_search(before.begin(), before.end(), std::make_pair(list.pi[k], list.pj[k]));
    if (existed) {
      EXPECT_EQ(list.xi_x[k], 1.0 + list.pi[k]);
      EXPECT_EQ(list.xi_y[k], 2.0 + list.pj[k]);
    } else {
      EXPECT_EQ(list.xi_x[k], 0.0);
    }
  }
}

TEST(NeighborList, TrackedDisplacementTriggersRebuildBeforeAnyContactIsMissed) {
  RunConfig c = testing::SmallPressureRun();
  SystemState s = CreateRandomPacking(c, 0.5);
  NeighborList list(0.3);
  list.Build(s);
  EXPECT_FALSE(list.NeedsRebuild(s));
  MotionParams mp;
  mp.gammadot = 0.5;  // affine drift only: the walls slide past the disks
  const double dt = 0.01;
  const int rebuilds = ShearCheckingNoContactIsMissed(s, list, mp, ForceParams{}, dt, 400);
  EXPECT_GT(rebuilds, 3);
  s.max_build_displacement2 = 0.0;
  list.Build(s);
  s.max_build_displacement2 = 0.149 * 0.149;
  EXPECT_FALSE(list.NeedsRebuild(s));
  s.max_build_displacement2 = 0.151 * 0.151;
  EXPECT_TRUE(list.NeedsRebuild(s));
}

// Without forces the disks follow the affine flow exactly (no non-affine
// displacement at all), so only the strain term of the criterion can trigger a
// rebuild, and pairs pass through each other: every pair that comes within reach
// must already be listed.
TEST(NeighborList, AffineShearAloneTriggersRebuildBeforeAnyContactIsMissed) {
  RunConfig c = testing::SmallPressureRun();
  SystemState s = CreateRandomPacking(c, 0.5);
  NeighborList list(0.3);
  list.Build(s);
  MotionParams mp;
  mp.gammadot = 0.5;
  ForceParams no_forces;
  no_forces.kn = 0.0;
  no_forces.kt = 0.0;
  const double dt = 0.01;
  const int rebuilds = ShearCheckingNoContactIsMissed(s, list, mp, no_forces, dt, 400);
  // 2 strain, one rebuild per skin / (2 r_max) = 0.2 strain: ~10, not one per ~25 steps.
  EXPECT_GE(rebuilds, 5);
  EXPECT_LE(rebuilds, 15);
}

// The rebuild criterion decides only when the list is rebuilt, never which touching
// pairs it holds or in what order, so a run rebuilt by the criterion and one rebuilt
// at every step are bitwise the same (dense, sheared, frictional: radii grown 25 %
// so that most disks touch).
TEST(NeighborList, RebuildCriterionLeavesTrajectoriesBitwiseUnchanged) {
  RunConfig c = testing::SmallPressureRun();
  SystemState a = CreateRandomPacking(c, 0.5);
  for (int k = 0; k < a.n_free; ++k) a.p.radius[k] *= 1.25;
  SystemState b = a;
  NeighborList list_a(0.3), list_b(0.3);
  list_a.Build(a);
  list_b.Build(b);
  MotionParams mp;
  mp.gammadot = 0.5;
  const double dt = 0.3 * *std::min_element(a.p.zeta.begin(), a.p.zeta.begin() + a.n_free) / 2000.0;
  ForceParams fp;
  fp.mu = 1.0;
  fp.dt = dt;
  mp.gammadot = 0.05 / (1500 * dt);  // 0.05 strain over the test (~25 affine rebuilds)
  long builds_before = list_a.builds();
  for (int step = 0; step < 1500; ++step) {
    if (list_a.NeedsRebuild(a)) list_a.Build(a);
    list_b.Build(b);
    ComputeContactForces(a, list_a, fp);
    ComputeContactForces(b, list_b, fp);
    AdvanceEuler(a, mp, dt);
    AdvanceEuler(b, mp, dt);
  }
  EXPECT_GT(list_a.builds() - builds_before, 2);
  EXPECT_LT(list_a.builds() - builds_before, 1500 / 4);
  for (int k = 0; k < a.total(); ++k) {
    ASSERT_EQ(a.p.x[k], b.p.x[k]) << k;
    ASSERT_EQ(a.p.y[k], b.p.y[k]) << k;
    ASSERT_EQ(a.p.theta[k], b.p.theta[k]) << k;
  }
}

}  // namespace
}  // namespace dst
