// The re-sort of the disks for locality (disk_order.hpp): it moves disks in memory
// and nothing else, and a run that re-sorts resumes, threads and writes its
// trajectories as one that does not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <map>
#include <numeric>
#include <random>
#include <utility>

#include "disk_order.hpp"
#include "packing.hpp"
#include "dst/engine/dynamics.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/engine/simulation.hpp"
#include "dst/engine/step_benchmark.hpp"
#include "test_util.hpp"

namespace dst {
namespace {

ForceParams FrictionalEverywhere() {
  ForceParams fp;
  fp.kn = 2000.0;
  fp.kt = 1000.0;
  fp.model = FrictionModel::kConstant;  // every contact has a spring
  fp.mu = 1.0;
  fp.dt = 1e-4;
  return fp;
}

struct Scene {
  SystemState s;
  NeighborList list{0.3};
};

Scene Prepared() {
  static const RunArchive archive = PrepareScene(ReferenceScene(128), testing::TempDir("disk_order"), 0.05);
  Scene sc;
  sc.s = archive.state;
  AssignDrag(sc.s);
  sc.list.Build(sc.s);
  sc.list.SetHistory(archive.history.i, archive.history.j, archive.history.xi_x, archive.history.xi_y);
  return sc;
}

std::vector<int> Shuffled(int n, unsigned seed) {
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  return order;
}

int LabelOf(const SystemState& s, int k) { return s.p.id.empty() ? k : s.p.id[static_cast<std::size_t>(k)]; }

// Each contact's spring keyed by its two labels, oriented from the lower label.
std::map<std::pair<int, int>, std::pair<double, double>> SpringsByLabel(const Scene& sc) {
  std::map<std::pair<int, int>, std::pair<double, double>> springs;
  for (std::size_t k = 0; k < sc.list.size(); ++k) {
    if (sc.list.xi_x[k] == 0.0 && sc.list.xi_y[k] == 0.0) continue;
    const int a = LabelOf(sc.s, sc.list.pi[k]), b = LabelOf(sc.s, sc.list.pj[k]);
    const double sign = a < b ? 1.0 : -1.0;
    springs[{std::min(a, b), std::max(a, b)}] = {sign * sc.list.xi_x[k], sign * sc.list.xi_y[k]};
  }
  return springs;
}

double MedianIndexDistance(const NeighborList& list, int n_free) {
  std::vector<int> d;
  for (std::size_t k = 0; k < list.size(); ++k)
    if (list.pj[k] < n_free) d.push_back(list.pj[k] - list.pi[k]);
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

TEST(DiskOrder, ReorderMovesDisksAndTheirSpringsAndChangesNoForce) {
  Scene before = Prepared();
  const auto springs_before = SpringsByLabel(before);
  ASSERT_GT(springs_before.size(), 50u);
  const ForceParams fp = FrictionalEverywhere();
  Scene after = before;
  ReorderFreeDisks(after.s, after.list, Shuffled(after.s.n_free, 7));
  ASSERT_EQ(after.s.p.id.size(), after.s.p.size());
  EXPECT_EQ(SpringsByLabel(after), springs_before);  // exactly: a spring only changes sign

  ComputeContactForces(before.s, before.list, fp);
  ComputeContactForces(after.s, after.list, fp);
  double largest_torque = 0.0;
  for (int k = 0; k < after.s.total(); ++k) {
    const auto was = static_cast<std::size_t>(LabelOf(after.s, k)), now = static_cast<std::size_t>(k);
    EXPECT_EQ(after.s.p.radius[now], before.s.p.radius[was]);
    EXPECT_EQ(after.s.p.x[now], before.s.p.x[was]);
    // the same pair forces summed in another order: equal to rounding
    EXPECT_NEAR(after.s.p.fx[now], before.s.p.fx[was], 1e-12 * (1.0 + std::abs(before.s.p.fx[was]))) << k;
    EXPECT_NEAR(after.s.p.fy[now], before.s.p.fy[was], 1e-12 * (1.0 + std::abs(before.s.p.fy[was]))) << k;
    EXPECT_NEAR(after.s.p.torque[now], before.s.p.torque[was], 1e-12 * (1.0 + std::abs(before.s.p.torque[was])));
    largest_torque = std::max(largest_torque, std::abs(before.s.p.torque[was]));
  }
  EXPECT_GT(largest_torque, 1e-3);  // the springs carry force: the test sees them
}

TEST(DiskOrder, ResortRestoresPositionOrderAndASortedStateStaysPut) {
  Scene sc = Prepared();
  const double sorted_distance = MedianIndexDistance(sc.list, sc.s.n_free);
  ReorderFreeDisks(sc.s, sc.list, Shuffled(sc.s.n_free, 11));
  EXPECT_GT(MedianIndexDistance(sc.list, sc.s.n_free), 3.0 * sorted_distance);
  ResortFreeDisks(sc.s, sc.list);
  EXPECT_LE(MedianIndexDistance(sc.list, sc.s.n_free), sorted_distance);
  const std::vector<int> order = FreeDiskPositionOrder(sc.s);
  for (int t = 0; t < sc.s.n_free; ++t) ASSERT_EQ(order[static_cast<std::size_t>(t)], t);
  const Scene once = sc;
  ResortFreeDisks(sc.s, sc.list);
  EXPECT_EQ(sc.s.p.x, once.s.p.x);
  EXPECT_EQ(sc.s.p.id, once.s.p.id);
  EXPECT_EQ(sc.list.xi_x, once.list.xi_x);
  // the labels invert
  const std::vector<int> slot = SlotOfLabel(sc.s.p);
  for (int k = 0; k < sc.s.total(); ++k) ASSERT_EQ(slot[static_cast<std::size_t>(sc.s.p.id[static_cast<std::size_t>(k)])], k);
}

// A bench scene prepared by a run that re-sorted has labels; its tiled copies are a
// new set of disks (the labels start again), and re-ordering those stays in bounds.
TEST(DiskOrder, TilingALabeledSceneStartsNewLabels) {
  Scene sc = Prepared();
  ReorderFreeDisks(sc.s, sc.list, Shuffled(sc.s.n_free, 3));
  RunArchive labeled;
  labeled.state = sc.s;
  for (std::size_t k = 0; k < sc.list.size(); ++k) {
    labeled.history.i.push_back(sc.list.pi[k]);
    labeled.history.j.push_back(sc.list.pj[k]);
    labeled.history.xi_x.push_back(sc.list.xi_x[k]);
    labeled.history.xi_y.push_back(sc.list.xi_y[k]);
  }
  ASSERT_FALSE(labeled.state.p.id.empty());
  RunConfig config = ReferenceScene(128);
  const RunArchive tiled = TileSceneInX(labeled, 3, &config);
  EXPECT_TRUE(tiled.state.p.id.empty());
  const RunArchive sorted = WithDiskOrder(tiled, BenchDiskOrder::kSorted);
  EXPECT_EQ(sorted.state.p.id.size(), sorted.state.p.size());
  EXPECT_LT(MedianContactIndexDistance(sorted), MedianContactIndexDistance(WithDiskOrder(tiled, BenchDiskOrder::kShuffled)));
}

// A short pressure run small enough to re-sort only when the tests lower the size.
RunConfig SortingRun() { return testing::CheckpointingRun(3.0, 0.1); }

// Runs c in dir with the re-sort on from one disk (the run's config hash: name).
RunSummary SortingRunIn(const RunConfig& c, const std::string& dir, const std::string& name, RunOptions o = {}) {
  o.output_dir = dir;
  o.sort_disks_from_n_for_tests = 1;
  return RunSimulation(c, testing::TestProvenance(name), o);
}

TEST(DiskOrder, ASortingRunResumesAndThreadsBitwiseAndKeepsEachDisksTrajectory) {
  const RunConfig c = SortingRun();
  const std::string straight_dir = testing::TempDir("sorting_straight");
  const RunSummary straight = SortingRunIn(c, straight_dir, "sorting");
  ASSERT_EQ(straight.termination, Termination::kCompleted) << straight.message;

  // Interrupted once past the first re-sorts, then resumed.
  RunOptions o;
  std::atomic<bool> stop{false};
  o.stop_requested = &stop;
  o.progress_interval_seconds = 0.0;
  o.on_progress = [&](const Progress& p) {
    if (p.phase == Phase::kShear && p.strain > 1.6) stop = true;
  };
  const std::string broken_dir = testing::TempDir("sorting_broken");
  ASSERT_EQ(SortingRunIn(c, broken_dir, "sorting", o).termination, Termination::kInterrupted);
  const RunSummary resumed = SortingRunIn(c, broken_dir, "sorting");
  ASSERT_EQ(resumed.termination, Termination::kCompleted) << resumed.message;
  testing::ExpectSameSummary(straight, resumed);

  RunConfig two = c;
  two.run.threads = 2;
  testing::ExpectSameSummary(straight, SortingRunIn(two, testing::TempDir("sorting_threads"), "sorting"));

  // The run re-sorted (its final state has labels that are not the identity), yet
  // every disk's snapshots follow one disk: y moves by far less than a row between
  // snapshots 0.1 strain apart, where a column following the memory slot would jump.
  const RunArchive archive = ReadRunArchive(straight_dir + "/run.h5");
  const std::vector<int>& id = archive.state.p.id;
  ASSERT_EQ(id.size(), archive.state.p.size());
  int moved = 0;
  for (std::size_t k = 0; k < id.size(); ++k) moved += id[k] != static_cast<int>(k) ? 1 : 0;
  EXPECT_GT(moved, 10);
  ASSERT_GT(archive.snapshots.size(), 20u);
  double largest_jump = 0.0;
  for (std::size_t t = 1; t < archive.snapshots.size(); ++t)
    for (int k = 0; k < archive.state.n_free; ++k)
      largest_jump = std::max(largest_jump, std::abs(archive.snapshots[t].y[k] - archive.snapshots[t - 1].y[k]));
  EXPECT_LT(largest_jump, 0.5);
}

}  // namespace
}  // namespace dst
