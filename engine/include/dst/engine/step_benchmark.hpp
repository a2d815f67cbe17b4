// The reference scene of the speed targets and a timer for the hot loop (neighbour
// list upkeep, contact forces, overdamped update), shared by `dst bench` and the
// Google Benchmark binary.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dst/engine/config.hpp"
#include "dst/engine/run_file.hpp"

namespace dst {

// 948 disks (or n), Lx scaled to keep the aspect ratio of 47 x ~21, pressure
// control, CLM f_cl/(P d) = 0.1, J = 1e-3, k_n/P = 2000, dt_factor 0.5.
RunConfig ReferenceScene(int n = 948);

// Brings the scene to a sheared dense state (compaction, settling and `strain` of
// shear) in work_dir and returns it.
RunArchive PrepareScene(const RunConfig& config, const std::string& work_dir, double strain = 0.05);

// `copies` copies of a prepared scene side by side in x (Lx times copies, the
// same height), with the contact history carried over, including pairs across
// the periodic seam (they join neighbouring copies). For large N: compacting a
// cell of 16 384 disks at the reference aspect ratio (4x taller than 948's)
// costs ~70x the 948-disk compaction, while the per-particle step cost is set by
// the local structure, which the copies keep. The config's n and lx follow.
RunArchive TileSceneInX(const RunArchive& scene, int copies, RunConfig* config);

// The memory order of a bench scene's free disks (disk_order.hpp): as prepared
// (the packing's position order, or a run's saved order), shuffled (what diffusion
// tends to over a long shear: a 2000-strain run's touching pairs had a median
// index distance of 227 of 948, a random order 279), or shuffled and then re-sorted, as
// a large run is every kDiskSortStrain.
enum class BenchDiskOrder { kAsPrepared, kShuffled, kSorted };
const char* ToString(BenchDiskOrder order);
// The scene with its free disks (and their springs) in that order; the shuffle is
// a Fisher-Yates draw from `seed`.
RunArchive WithDiskOrder(const RunArchive& scene, BenchDiskOrder order, std::uint64_t seed = 1);
// Median of |j - i| over the touching free-free pairs among the scene's contact
// history pairs (overlap by geometry): how far apart in memory touching disks are.
double MedianContactIndexDistance(const RunArchive& scene);

struct StepTiming {
  long steps = 0;
  int particles = 0;         // free + wall disks
  double seconds = 0.0;
  double ns_per_particle_step = 0.0;
  double steps_per_strain = 0.0;
  double evaluations_per_strain = 0.0;  // force evaluations (rkc: stages per step)
  double seconds_per_strain = 0.0;
  double pairs_per_particle = 0.0;     // pairs in the neighbour list, touching or not
  double ns_per_pair_step = 0.0;       // per pair in the neighbour list (touching or not)
  double contacts_per_particle = 0.0;
  long list_builds = 0;
};

// Times `steps` steps of the shear loop from the prepared state, with the
// config's integrator (euler, or rkc with its stages; one rkc step is s evaluations).
StepTiming TimeSteps(const RunConfig& config, const RunArchive& scene, long steps, int threads = 1);

// One configuration of a round-robin measurement (TimeInRounds).
struct TimedCase {
  const RunConfig* config = nullptr;
  const RunArchive* scene = nullptr;
  int threads = 1;
  long steps = 0;
};

// Times every case once per round, the cases in the given order, for `rounds`
// rounds: timings[case][round]. A slow minute of a shared machine then slows one
// round of every case instead of every repeat of one, and a ratio of two cases
// taken within each round cancels it.
std::vector<std::vector<StepTiming>> TimeInRounds(const std::vector<TimedCase>& cases, int rounds);

}  // namespace dst
