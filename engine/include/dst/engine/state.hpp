// The simulated system as structure-of-arrays. Free disks come first (indices
// 0..n_free-1), then the bottom wall disks, then the top wall disks: the same
// contact code serves disk-disk and disk-wall pairs (LAMMPS GRANULAR style).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

namespace dst {

enum class ParticleKind : std::uint8_t { kFree = 0, kBottomWall = 1, kTopWall = 2 };

// Stokes drag prefactors (issue 2, model item 2; paper: F = -3 pi eta0/(1-phi0) (V - V^a)).
inline constexpr double kPhi0 = 0.76;
inline double TranslationalDrag(double diameter, double eta0 = 1.0) {
  return 3.0 * M_PI * eta0 * diameter / (1.0 - kPhi0);
}
inline double RotationalDrag(double diameter, double eta0 = 1.0) {
  return M_PI * eta0 * diameter * diameter * diameter / (1.0 - kPhi0);
}

struct Particles {
  // positions (x wrapped into [0, lx)), orientation, velocities of the last step
  std::vector<double> x, y, theta, vx, vy, omega;
  std::vector<double> radius;
  std::vector<double> zeta;      // translational drag coefficient
  std::vector<double> zeta_rot;  // rotational drag coefficient
  std::vector<double> mu;        // per-disk friction coefficient (binary rule); walls: mu
  std::vector<ParticleKind> kind;
  // Each disk's label at creation, once a run has re-sorted its free disks for
  // locality (disk_order.hpp); empty: the present order is the creation order.
  // Output is written by label, so trajectories keep their disks.
  std::vector<int> id;
  // accumulated by the force pass
  std::vector<double> fx, fy, torque;
  // displacement since the last neighbour-list build (tracked by the position update)
  std::vector<double> dx_build, dy_build;

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n) {
    for (auto* v : {&x, &y, &theta, &vx, &vy, &omega, &radius, &zeta, &zeta_rot, &mu, &fx, &fy,
                    &torque, &dx_build, &dy_build})
      v->assign(n, 0.0);
    kind.assign(n, ParticleKind::kFree);
    id.clear();  // a new set of disks: the present order is their creation order
  }
};

// Everything needed to continue a run exactly (together with the contact history
// kept by the neighbour list).
struct SystemState {
  Particles p;
  int n_free = 0;
  int n_bottom = 0;  // bottom wall disks follow the free disks
  int n_top = 0;     // then the top wall disks
  double lx = 0.0;
  double y_bottom = 0.0;  // centre line of the bottom wall disks (fixed)
  double y_top = 0.0;     // centre line of the top wall disks
  double v_top = 0.0;     // top wall y velocity of the last step
  double wall_radius_bottom = 0.5;  // mean radius of the wall disks: the wall surface
  double wall_radius_top = 0.5;
  double free_area = 0.0;  // sum of free disk areas
  // Largest squared non-affine displacement since the last list build (displacement
  // minus the affine flow gammadot (y - y_mid) x at the disk) ...
  double max_build_displacement2 = 0.0;
  // ... and the affine strain sheared since then (NeighborList::NeedsRebuild).
  double build_strain = 0.0;

  int first_bottom() const { return n_free; }
  int first_top() const { return n_free + n_bottom; }
  int total() const { return n_free + n_bottom + n_top; }
  double gap() const { return y_top - y_bottom; }
  double y_mid() const { return 0.5 * (y_top + y_bottom); }
  // The top wall's drag in y: the sum of its disks' Stokes drags (pressure control
  // moves the wall at (F - P lx) / this).
  double top_wall_drag() const {
    double z = 0.0;
    for (int k = first_top(); k < total(); ++k) z += p.zeta[k];
    return z;
  }
  // Area fraction over the accessible height between the two wall surfaces.
  double global_phi() const {
    return free_area / (lx * (gap() - wall_radius_bottom - wall_radius_top));
  }
  // Periodic minimum image along x.
  double wrap_dx(double dx) const { return dx - lx * std::nearbyint(dx / lx); }
};

}  // namespace dst
