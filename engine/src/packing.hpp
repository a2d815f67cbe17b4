// Initial configurations: rough walls of glued disks and a random non-overlapping
// placement of the free disks (random sequential addition).
#pragma once

#include <cstdint>
#include <random>

#include "dst/engine/config.hpp"
#include "dst/engine/state.hpp"

namespace dst {

// Uniform double in [0, 1) from the top 53 bits: std::mt19937_64's sequence is fixed
// by the C++ standard, std::uniform_real_distribution's mapping is not.
inline double Uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Reorders the free disks in memory: rows of height 1 (mean diameter) in y, by x
// within a row, so that touching disks sit close in memory (packing.cpp).
void SortFreeDisksByPosition(SystemState& s);

// Builds walls and free disks at a loose area fraction (place_phi) from the seed,
// in SortFreeDisksByPosition order. Per-disk friction (binary rule) and drag
// coefficients are set here too.
SystemState CreateRandomPacking(const RunConfig& config, double place_phi = 0.45);

// Sets mu_i of every particle for the configured friction rule. Binary: exactly
// round(N_f n) free disks, chosen from the seed, have mu_i = mu; wall disks have
// mu_i = mu, so a wall contact is frictional iff its free disk is.
void AssignFriction(SystemState& s, const RunConfig& config);

// Drag coefficients from the diameters.
void AssignDrag(SystemState& s);

}  // namespace dst
