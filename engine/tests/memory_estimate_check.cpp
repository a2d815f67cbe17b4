// EstimateRunMemory against what a real run allocates. Its own executable (not
// engine_tests): it replaces the global operator new/delete to track the heap's
// peak, which must not slow or perturb the other tests.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "dst/engine/memory_estimate.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "packing.hpp"
#include "dst/engine/simulation.hpp"
#include "test_util.hpp"

namespace {

std::atomic<long long> g_live{0}, g_peak{0};
// Each block carries its size in a header, max_align_t wide so alignment holds.
constexpr std::size_t kHeader = alignof(std::max_align_t);

}  // namespace

void* operator new(std::size_t size) {
  void* block = std::malloc(size + kHeader);
  if (!block) throw std::bad_alloc();
  *static_cast<std::size_t*>(block) = size;
  const long long live = g_live.fetch_add(static_cast<long long>(size)) + static_cast<long long>(size);
  long long peak = g_peak.load();
  while (live > peak && !g_peak.compare_exchange_weak(peak, live)) {
  }
  return static_cast<char*>(block) + kHeader;
}

void operator delete(void* p) noexcept {
  if (!p) return;
  void* block = static_cast<char*>(p) - kHeader;
  g_live.fetch_sub(static_cast<long long>(*static_cast<std::size_t*>(block)));
  std::free(block);
}

void operator delete(void* p, std::size_t) noexcept { operator delete(p); }

// The nothrow forms too (std::stable_sort's temporary buffer uses them): a block
// from the library's nothrow new freed by the delete above would be read before
// its start (ASan caught it).
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return operator new(size);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}

void operator delete(void* p, const std::nothrow_t&) noexcept { operator delete(p); }

// The array forms forward to the tracked ones, so every block has the header.
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { operator delete(p); }

namespace dst {
namespace {

// The heap's peak above what was live when it started, over one fresh run of c.
double PeakBytesOfRun(const RunConfig& c, const std::string& name) {
  RunOptions o;
  o.output_dir = testing::TempDir(name);
  Provenance prov;
  prov.config_hash = name;
  prov.resolved_yaml = "test: " + name + "\n";
  const long long before = g_live.load();
  g_peak.store(before);
  const RunSummary s = RunSimulation(c, prov, o);
  EXPECT_EQ(s.termination, Termination::kCompleted) << s.message;
  return static_cast<double>(g_peak.load() - before);
}

// A small run that exercises every array the estimate counts: samples, several
// snapshots, checkpoints, rkc's scratch.
RunConfig SmallScene(int n, double lx) {
  RunConfig c = testing::SmallPressureRun(2e-2, n, lx);
  c.run.strain = 1.0;
  c.run.settle_strain = 0.2;
  c.run.transient = 0.2;
  c.run.sample_every = 0.01;
  c.run.checkpoint_every = 0.25;
  c.run.integrator = Integrator::kRkc;
  c.output.snapshot_every = 0.1;
  return c;
}

TEST(MemoryEstimate, BoundsTheHeapPeakOfARealRunWithinItsOrder) {
  const RunConfig c = SmallScene(200, 16.0);
  const double peak = PeakBytesOfRun(c, "memory_small");
  const double estimate = EstimateRunMemory(c).total_bytes();
  EXPECT_GE(estimate, peak);
  EXPECT_LE(estimate, 10.0 * peak) << "peak " << peak;
}

TEST(MemoryEstimate, GrowsWithTheSceneAsTheHeapDoes) {
  // Three times the disks in a box as high: what scales must be bounded, and of
  // the same order, without the fixed part of either run.
  const RunConfig small = SmallScene(120, 12.0), large = SmallScene(360, 36.0);
  const double measured = PeakBytesOfRun(large, "memory_large") - PeakBytesOfRun(small, "memory_small2");
  const double estimated = EstimateRunMemory(large).total_bytes() - EstimateRunMemory(small).total_bytes();
  ASSERT_GT(measured, 0.0);
  EXPECT_GE(estimated, measured);
  EXPECT_LE(estimated, 10.0 * measured) << "measured growth " << measured;
}

TEST(MemoryEstimate, BoundsThePairsAndWallDisksOfARealPacking) {
  const RunConfig c = SmallScene(400, 24.0);
  SystemState s = CreateRandomPacking(c);
  NeighborList list;
  list.Build(s);
  const MemoryEstimate e = EstimateRunMemory(c);
  EXPECT_GE(e.pairs, static_cast<double>(list.size()));
  EXPECT_GE(e.wall_disks, static_cast<double>(s.n_bottom + s.n_top));
  EXPECT_LE(e.wall_disks, 2.0 * static_cast<double>(s.n_bottom + s.n_top));
}

TEST(MemoryEstimate, RefusesWhatCannotFitNamingTheKey) {
  RunConfig c;
  c.system.lx = 1e200;
  c.system.excluded_layers = 0.0;  // else the band check refuses it first (no gap to measure in)
  std::string why;
  ASSERT_TRUE(c.IsValid(&why)) << why;
  EXPECT_FALSE(FitsInMemory(c, 24.0 * (1ull << 30), &why));
  EXPECT_EQ(why.rfind("system.lx: 1e+200: a run would need ", 0), 0u) << why;
  EXPECT_NE(why.find("this machine has 24 GiB"), std::string::npos) << why;

  RunConfig many;
  many.system.n = 10'000'000;
  many.system.lx = 4.0;
  many.run.strain = 1e4;
  many.output.snapshot_every = 1.0;
  ASSERT_TRUE(many.IsValid(&why)) << why;
  EXPECT_FALSE(FitsInMemory(many, 1e12, &why));
  EXPECT_EQ(why.rfind("system.n: ", 0), 0u) << why;

  RunConfig bins;
  bins.output.velocity_bins = 2'000'000'000;
  EXPECT_FALSE(FitsInMemory(bins, 24.0 * (1ull << 30), &why));
  EXPECT_EQ(why.rfind("output.velocity_bins: ", 0), 0u) << why;

  EXPECT_TRUE(FitsInMemory(RunConfig{}, 24.0 * (1ull << 30), &why));
  EXPECT_TRUE(FitsInMemory(c, 0.0, &why)) << "an unknown machine size admits everything";
}

}  // namespace
}  // namespace dst
