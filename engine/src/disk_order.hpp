// Memory order of the free disks (issue 19: locality). The pair kernel reads both
// disks of every pair, so disks that touch should sit close in memory. The packing
// is created in this order, but over a long shear the disks diffuse across rows:
// after 2000 strain at J = 0.1 (N = 948) the median index distance of a contact was
// 233, against 316 for a random order and 38 right after a sort. Runs of
// kSortDisksFromN disks or more re-sort every kDiskSortStrain of shear (phases.cpp);
// below that size every array fits a core's L2 and the order of the packing stays,
// so no smaller run's bits change (docs/performance.md).
#pragma once

#include <vector>

#include "dst/engine/neighbor_list.hpp"
#include "dst/engine/state.hpp"

namespace dst {

inline constexpr int kSortDisksFromN = 2048;
inline constexpr double kDiskSortStrain = 1.0;

// The free disks in position order: rows of height 1 (the mean diameter) in y from
// the bottom wall, by x within a row, ties in the present order. Entry t is the
// present index of the disk that goes to index t.
std::vector<int> FreeDiskPositionOrder(const SystemState& s);

// Moves every per-disk array of the free disks to `order` (FreeDiskPositionOrder's
// convention). With keep_labels the disks' creation labels (Particles::id, made
// the identity first if empty) move with them, so output stays in creation order.
void PermuteFreeDisks(SystemState& s, const std::vector<int>& order, bool keep_labels);

// Moves the free disks to `order` during a run: the state, the labels and the
// contact history (each spring goes with its pair, negated when the pair's lower
// index changes side), then rebuilds the list. The physics is that of the state
// before; only the order of each disk's force sum changes, in the last bits.
void ReorderFreeDisks(SystemState& s, NeighborList& list, const std::vector<int>& order);
// ReorderFreeDisks to FreeDiskPositionOrder: what large runs do every kDiskSortStrain.
void ResortFreeDisks(SystemState& s, NeighborList& list);

// The slot of each creation label: slot[id] = present index (the identity when
// the labels are empty). Output (snapshots, the particle groups) is written by label.
std::vector<int> SlotOfLabel(const Particles& p);

}  // namespace dst
