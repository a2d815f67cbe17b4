#include "packing.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

#include "disk_order.hpp"

namespace dst {

namespace {

double DrawDiameter(std::mt19937_64& rng, double polydispersity) {
  return 1.0 - polydispersity + 2.0 * polydispersity * Uniform01(rng);
}

// A row of wall disks touching each other along the whole periodic length: draw
// diameters until they cover lx, then space the centres to close the row exactly.
std::vector<double> DrawWallRow(std::mt19937_64& rng, double lx, double polydispersity) {
  std::vector<double> d;
  double total = 0.0;
  while (total < lx) {
    d.push_back(DrawDiameter(rng, polydispersity));
    total += d.back();
  }
  return d;
}

}  // namespace

void AssignDrag(SystemState& s) {
  for (std::size_t k = 0; k < s.p.size(); ++k) {
    const double diameter = 2.0 * s.p.radius[k];
    s.p.zeta[k] = TranslationalDrag(diameter);
    s.p.zeta_rot[k] = RotationalDrag(diameter);
  }
}

void AssignFriction(SystemState& s, const RunConfig& config) {
  const double mu = config.friction.mu;
  std::fill(s.p.mu.begin(), s.p.mu.end(), 0.0);
  for (int k = s.n_free; k < s.total(); ++k) s.p.mu[k] = mu;
  switch (config.friction.model) {
    case FrictionModel::kFrictionless:
      std::fill(s.p.mu.begin(), s.p.mu.end(), 0.0);
      break;
    case FrictionModel::kConstant:
    case FrictionModel::kCriticalLoad:
    case FrictionModel::kCriticalLoadShifted:
      // The rule, not mu_i, decides; mu_i is kept for the record.
      std::fill(s.p.mu.begin(), s.p.mu.begin() + s.n_free, mu);
      break;
    case FrictionModel::kBinary: {
      // A separate stream from the packing's, so N_f changes only who is frictional.
      std::mt19937_64 rng(config.system.seed ^ 0x9e3779b97f4a7c15ULL);
      std::vector<int> order(s.n_free);
      std::iota(order.begin(), order.end(), 0);
      for (int k = s.n_free - 1; k > 0; --k) {  // Fisher-Yates with our own uniform
        const int r = static_cast<int>(Uniform01(rng) * (k + 1));
        std::swap(order[k], order[r]);
      }
      const int n_frictional =
          static_cast<int>(std::lround(config.friction.frictional_fraction * s.n_free));
      for (int k = 0; k < n_frictional; ++k) s.p.mu[order[k]] = mu;
      break;
    }
  }
}

// Memory order of the free disks: rows of one mean diameter in y, by x within a
// row. The pair kernel reads both disks of every pair, so disks that touch should
// sit close in memory; random sequential addition leaves them scattered, which
// made 4096 disks cost ~1.7x per disk what 948 do (docs/performance.md). Shear
// keeps this order for a while (a row moves together with the affine flow and only
// wraps in x), but the disks diffuse across rows; large runs re-sort
// (disk_order.hpp).
void SortFreeDisksByPosition(SystemState& s) {
  PermuteFreeDisks(s, FreeDiskPositionOrder(s), /*keep_labels=*/false);  // the creation order itself
}

namespace {

// Random sequential addition of the free disks (diameters free_d) between the
// wall rows of s, drawing positions from rng.
void PlaceFreeDisksRandomly(SystemState& s, const std::vector<double>& free_d, double poly, double place_phi,
                            std::mt19937_64& rng) {
  const int n = static_cast<int>(free_d.size());
  const double lx = s.lx;
  // Random sequential addition, largest disks first (they are the hardest to fit),
  // checked against a cell grid of already placed disks.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return free_d[a] > free_d[b]; });
  const double d_max = 1.0 + poly;
  const double y_min = s.y_bottom + 0.5 * d_max;  // clear of the tallest wall disk
  const double y_max = s.y_top - 0.5 * d_max;
  const int ncx = std::max(1, static_cast<int>(lx / d_max));
  const int ncy = std::max(1, static_cast<int>((y_max - y_min) / d_max) + 1);
  const double cx_size = lx / ncx, cy_size = (y_max - y_min) / ncy;
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(ncx) * ncy);
  auto cell = [&](double x, double y, int& cx, int& cy) {
    cx = std::clamp(static_cast<int>(x / cx_size), 0, ncx - 1);
    cy = std::clamp(static_cast<int>((y - y_min) / cy_size), 0, ncy - 1);
  };
  const int reach_x = static_cast<int>(std::ceil(d_max / cx_size));
  const int reach_y = static_cast<int>(std::ceil(d_max / cy_size));
  for (int idx : order) {
    const double r = 0.5 * free_d[idx];
    bool placed = false;
    for (int attempt = 0; attempt < 200000 && !placed; ++attempt) {
      const double x = lx * Uniform01(rng);
      // The whole disk stays above the tallest wall disk and below the top row,
      // so it can never start overlapping a wall disk.
      const double y = y_min + r + Uniform01(rng) * (y_max - y_min - 2.0 * r);
      int cx, cy;
      cell(x, y, cx, cy);
      bool clash = false;
      for (int oy = -reach_y; oy <= reach_y && !clash; ++oy) {
        const int gy = cy + oy;
        if (gy < 0 || gy >= ncy) continue;
        for (int ox = -reach_x; ox <= reach_x && !clash; ++ox) {
          const int gx = ((cx + ox) % ncx + ncx) % ncx;
          for (int other : grid[gy * ncx + gx]) {
            const double dx = s.wrap_dx(s.p.x[other] - x);
            const double dy = s.p.y[other] - y;
            const double min_d = r + s.p.radius[other];
            if (dx * dx + dy * dy < min_d * min_d) {
              clash = true;
              break;
            }
          }
        }
      }
      if (clash) continue;
      s.p.x[idx] = x;
      s.p.y[idx] = y;
      s.p.radius[idx] = r;
      s.p.kind[idx] = ParticleKind::kFree;
      grid[cy * ncx + cx].push_back(idx);
      placed = true;
    }
    if (!placed)
      throw std::runtime_error(fmt::format(
          "random placement failed for disk {} at area fraction {}: lower the placement density",
          idx, place_phi));
  }
}

}  // namespace

SystemState CreateRandomPacking(const RunConfig& config, double place_phi) {
  std::mt19937_64 rng(config.system.seed);
  const double lx = config.system.lx;
  const double poly = config.system.polydispersity;
  const int n = config.system.n;

  std::vector<double> free_d(n);
  double free_area = 0.0;
  for (double& d : free_d) {
    d = DrawDiameter(rng, poly);
    free_area += 0.25 * M_PI * d * d;
  }
  const std::vector<double> bottom_d = DrawWallRow(rng, lx, poly);
  const std::vector<double> top_d = DrawWallRow(rng, lx, poly);
  auto mean = [](const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  };

  SystemState s;
  s.n_free = n;
  s.n_bottom = static_cast<int>(bottom_d.size());
  s.n_top = static_cast<int>(top_d.size());
  s.lx = lx;
  s.free_area = free_area;
  s.wall_radius_bottom = 0.5 * mean(bottom_d);
  s.wall_radius_top = 0.5 * mean(top_d);
  s.y_bottom = 0.0;
  const double accessible = free_area / (lx * place_phi);
  s.y_top = s.y_bottom + accessible + s.wall_radius_bottom + s.wall_radius_top;
  s.p.resize(s.total());

  auto place_row = [&](const std::vector<double>& d, int first, double y, ParticleKind kind) {
    const double total = std::accumulate(d.begin(), d.end(), 0.0);
    const double scale = lx / total;
    double x = 0.0;
    for (std::size_t k = 0; k < d.size(); ++k) {
      const int idx = first + static_cast<int>(k);
      s.p.x[idx] = (x + 0.5 * d[k]) * scale;
      s.p.y[idx] = y;
      s.p.radius[idx] = 0.5 * d[k];
      s.p.kind[idx] = kind;
      x += d[k];
    }
  };
  place_row(bottom_d, s.first_bottom(), s.y_bottom, ParticleKind::kBottomWall);
  place_row(top_d, s.first_top(), s.y_top, ParticleKind::kTopWall);

  PlaceFreeDisksRandomly(s, free_d, poly, place_phi, rng);
  AssignDrag(s);
  // Friction before the sort: the frictional set is drawn over the placement order,
  // so memory order never changes who is frictional (physics version 2's sets).
  AssignFriction(s, config);
  SortFreeDisksByPosition(s);
  return s;
}

}  // namespace dst
