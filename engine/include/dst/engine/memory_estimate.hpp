// An upper bound of the memory one run allocates, from its validated configuration
// alone, so a configuration that cannot fit is refused before anything is computed
// (`dst check`, and every run's validation) instead of dying in bad_alloc mid-run.
// Each part follows the arrays that the engine sizes in proportion to it (the
// constants in memory_estimate.cpp name them); tests hold the bound to the real
// peak of a small run (engine/tests/memory_estimate_check.cpp).
#pragma once

#include <string>
#include <vector>

#include "dst/engine/config.hpp"

namespace dst {

// One part of the estimate: what it holds, its bytes, and the keys it grows with,
// each with how far the configuration sets it beyond its default (the key to name).
struct MemoryPart {
  std::string what;  // "the 2e+200 disks (948 free, 2e+200 in the walls) and their arrays"
  double bytes = 0.0;
  struct Driver {
    const char* key;
    double value;
    double growth;  // the part's size relative to the default's, along this key alone
  };
  std::vector<Driver> drivers;
};

struct MemoryEstimate {
  double free_disks = 0.0, wall_disks = 0.0;
  double pairs = 0.0;       // neighbour-list pairs (an upper bound of the density)
  double grid_cells = 0.0;  // the packing's and the neighbour list's cell grids over the box
  double samples = 0.0;     // observable samples over the run
  double snapshots = 0.0;   // particle snapshots over the run
  std::vector<MemoryPart> parts;
  double total_bytes() const;
  // The part with the most bytes.
  const MemoryPart& largest() const;
};

// The estimate of a configuration that passed RunConfig::IsValid (doubles
// throughout: an absurd system.lx gives an absurd but finite or infinite number,
// never an overflowed count).
MemoryEstimate EstimateRunMemory(const RunConfig& config);

// Physical memory of this machine in bytes (0 when the system does not say).
double PhysicalMemoryBytes();

// "1.5 GiB", "3.2 TiB", or "2.4e+203 bytes" beyond.
std::string FormatBytes(double bytes);

// Ceres-style, like RunConfig::IsValid: false, with *why = "key: value: constraint"
// naming the key that drives the largest part, when the estimate exceeds
// budget_bytes (a budget <= 0 admits everything: the machine's size is unknown).
bool FitsInMemory(const RunConfig& config, double budget_bytes, std::string* why);

}  // namespace dst
