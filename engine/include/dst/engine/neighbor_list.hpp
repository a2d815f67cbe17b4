// Verlet list with a skin, built from a cell list, holding the tangential spring
// history beside the pairs (data-oriented: parallel arrays indexed by pair).
#pragma once

#include <utility>
#include <vector>

#include "dst/engine/state.hpp"

namespace dst {

// Per-pair results of the last force pass, kept beside the list for measurement.
struct PairForces {
  std::vector<double> fx, fy;   // total contact force on disk i (the lower index)
  std::vector<double> cross;    // n x f_t (scalar in 2D); torque on k is radius_k * cross
  std::vector<double> fn;       // normal force magnitude (0 when not touching)
  std::vector<double> mu;       // mu_ij used this step (0: frictionless or not touching)
  std::vector<double> bx, by;   // branch vector x_j - x_i (minimum image)
  std::vector<double> rel_overlap;  // overlap / (r_i + r_j), 0 when not touching
  void resize(std::size_t n) {
    for (auto* v : {&fx, &fy, &cross, &fn, &mu, &bx, &by, &rel_overlap}) v->assign(n, 0.0);
  }
};

// The skin of every run's list (RunContext): pairs closer than r_i + r_j + this.
inline constexpr double kRunNeighborSkin = 0.3;

class NeighborList {
 public:
  explicit NeighborList(double skin = kRunNeighborSkin) : skin_(skin) {}

  // True when a pair outside the list may have come into contact since the last
  // build (O(1): the position update tracks the displacements). Pair separations
  // change by the two disks' non-affine displacements (each <= D, the largest since
  // the build) plus the affine shear of their y-distance. For a pair touching now
  // that distance is < 2 r_max now and < 2 r_max + 4 D at any time since the build
  // (each disk's y moved by <= 2 D in between): rebuild once
  // 2 D + strain (2 r_max + 4 D) > skin. With the absolute displacement
  // instead, a disk near a wall at J = 0.1 forced a rebuild every ~25 steps.
  bool NeedsRebuild(const SystemState& s) const;
  // Rebuilds the pair list from a cell list, carries the tangential history of
  // pairs present in both lists and resets the displacement tracking.
  void Build(SystemState& s);
  // Replaces the history with the given (i, j, xi_x, xi_y) entries (restart);
  // pairs not in the list are dropped, which is exact since a pair outside the
  // list is not touching and its history is zero.
  void SetHistory(const std::vector<int>& i, const std::vector<int>& j,
                  const std::vector<double>& xi_x, const std::vector<double>& xi_y);

  // All pairs (i < j) closer than r_i + r_j + skin, no wall-wall pairs; O(N^2),
  // the reference the cell list is tested against.
  static std::vector<std::pair<int, int>> BruteForcePairs(const SystemState& s, double skin);

  std::size_t size() const { return pi.size(); }
  double skin() const { return skin_; }
  long builds() const { return builds_; }

  std::vector<int> pi, pj;         // pairs, sorted by (i, j), i < j
  std::vector<double> xi_x, xi_y;  // tangential spring history per pair
  // Unit normal of each pair at the last force pass with ForceParams::store_normals
  // (0 when apart); scratch for rkc, not part of the state.
  std::vector<double> normal_x, normal_y;
  PairForces forces;
  // Scratch of the force pass: the touching pairs' list indices (dynamics.cpp,
  // PairKernel; their geometry is scratch of one block of pairs there), not part of
  // the state.
  std::vector<int> touch_k;
  // How many touching pairs the last force pass gathered into touch_k[0..count),
  // in list order: the one-thread pass without stored pair forces gathers them in
  // one run; -1 otherwise (each thread's range has its own), and after a build.
  // rkc's spring-rate pass visits only those pairs when it can.
  long touch_count = -1;

 private:
  double skin_;
  long builds_ = 0;
  std::size_t built_for_ = 0;  // particle count of the last build
  double r_max_ = 0.0;         // largest radius at the last build
  // scratch reused across builds
  std::vector<int> cell_head_, cell_next_, candidates_;
  std::vector<int> old_pi_, old_pj_;
  std::vector<double> old_xi_x_, old_xi_y_;
};

}  // namespace dst
