// Overdamped dynamics: contact forces (fast kernel), then velocities from the
// exact balance of drag and contact forces, then the explicit position update.
#pragma once

#include "dst/engine/config.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "dst/engine/state.hpp"

namespace dst {

struct ForceParams {
  double kn = 2000.0;
  double kt = 1000.0;
  FrictionModel model = FrictionModel::kCriticalLoad;
  double mu = 1.0;
  double critical_load = 0.1;  // the paper's f_cl, a force in the run's units (Units)
  double dt = 1e-3;  // the tangential spring integrates v_t dt
  int threads = 1;
  // Keep every pair's force, normal force, mu, branch and overlap in list.forces
  // (measurement, snapshots, LocateWorstOverlap need them). false on the steps that
  // measure nothing: one thread then adds the forces to the disks inside the pair
  // loop, bitwise the same particle forces, ~25 % less time (docs/performance.md).
  bool keep_pair_forces = true;
  // rkc: also keep every pair's unit normal in list.normal_x/normal_y for the
  // spring-rate pass (TangentialSpringRates), sparing it the geometry.
  bool store_normals = false;
};

struct ForceStats {
  double max_rel_overlap = 0.0;  // max overlap / (r_i + r_j)
  int worst_i = -1, worst_j = -1;
  double sum_overlap = 0.0;  // over touching pairs
  long touching = 0;
};

// Fills p.fx, p.fy, p.torque (and list.forces when fp.keep_pair_forces) from
// positions, last-step velocities and the history beside the list (which it advances).
// The worst pair is not searched here (the hot path); LocateWorstOverlap finds it.
ForceStats ComputeContactForces(SystemState& s, NeighborList& list, const ForceParams& fp);
void LocateWorstOverlap(const NeighborList& list, int* i, int* j);

enum class WallMotion {
  kFixedGap,       // volume control, or walls fixed
  kPressureLoad,   // top wall free in y under the load P lx
  kConstantSpeed,  // top wall driven at a given y speed (volume compaction)
};

struct MotionParams {
  double gammadot = 0.0;
  WallMotion wall = WallMotion::kFixedGap;
  double load = 0.0;             // P lx, pushing the top wall down
  double wall_speed = 0.0;       // kConstantSpeed
  double zeta_wall = 1.0;        // drag of the top wall in y
  // Compaction only: the fluid follows the top wall affinely in y ("drained"
  // compaction), so disks are not squeezed through the fluid (REFERENCE.md).
  bool drained = false;
};

// Velocities from force balance (drag relative to the affine flow
// V^a = gammadot (y - y_mid) x, Omega^a = -gammadot/2) and one Euler step.
// Returns the largest non-affine displacement of a free disk this step.
double AdvanceEuler(SystemState& s, const MotionParams& mp, double dt);

// Sets only the velocities (no motion), used by the rkc stages.
void ComputeVelocities(SystemState& s, const MotionParams& mp);

}  // namespace dst
