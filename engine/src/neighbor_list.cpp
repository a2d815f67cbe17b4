#include "dst/engine/neighbor_list.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace dst {

namespace {

bool BothWalls(const SystemState& s, int i, int j) {
  return s.p.kind[i] != ParticleKind::kFree && s.p.kind[j] != ParticleKind::kFree;
}

bool WithinReach(const SystemState& s, int i, int j, double skin) {
  const double dx = s.wrap_dx(s.p.x[j] - s.p.x[i]);
  const double dy = s.p.y[j] - s.p.y[i];
  const double reach = s.p.radius[i] + s.p.radius[j] + skin;
  return dx * dx + dy * dy < reach * reach;
}

}  // namespace

bool NeighborList::NeedsRebuild(const SystemState& s) const {
  if (built_for_ != s.p.size()) return true;
  const double d = std::sqrt(s.max_build_displacement2);
  return 2.0 * d + s.build_strain * (2.0 * r_max_ + 4.0 * d) > skin_;
}

std::vector<std::pair<int, int>> NeighborList::BruteForcePairs(const SystemState& s, double skin) {
  std::vector<std::pair<int, int>> pairs;
  const int n = s.total();
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (!BothWalls(s, i, j) && WithinReach(s, i, j, skin)) pairs.emplace_back(i, j);
  return pairs;
}

void NeighborList::Build(SystemState& s) {
  const int n = s.total();
  const double r_max = *std::max_element(s.p.radius.begin(), s.p.radius.end());
  r_max_ = r_max;
  const double cell_min = 2.0 * r_max + skin_;
  // At least 3 cells along the periodic x so the 3x3 stencil never visits a cell twice.
  const int ncx = std::max(3, static_cast<int>(std::floor(s.lx / cell_min)));
  const double cell_x = s.lx / ncx;
  double y_lo = s.p.y[0], y_hi = s.p.y[0];
  for (int k = 0; k < n; ++k) {
    y_lo = std::min(y_lo, s.p.y[k]);
    y_hi = std::max(y_hi, s.p.y[k]);
  }
  const int ncy = std::max(1, static_cast<int>(std::floor((y_hi - y_lo) / cell_min)) + 1);
  const double cell_y = cell_min;

  cell_head_.assign(static_cast<std::size_t>(ncx) * ncy, -1);
  cell_next_.assign(n, -1);
  auto cell_of = [&](int k, int& cx, int& cy) {
    cx = std::clamp(static_cast<int>(s.p.x[k] / cell_x), 0, ncx - 1);
    cy = std::clamp(static_cast<int>((s.p.y[k] - y_lo) / cell_y), 0, ncy - 1);
  };
  // Insert in reverse so each cell's chain lists particles in increasing index.
  for (int k = n - 1; k >= 0; --k) {
    int cx, cy;
    cell_of(k, cx, cy);
    const int c = cy * ncx + cx;
    cell_next_[k] = cell_head_[c];
    cell_head_[c] = k;
  }

  old_pi_.swap(pi);
  old_pj_.swap(pj);
  old_xi_x_.swap(xi_x);
  old_xi_y_.swap(xi_y);
  pi.clear();
  pj.clear();

  for (int i = 0; i < n; ++i) {
    int cx, cy;
    cell_of(i, cx, cy);
    candidates_.clear();
    for (int oy = -1; oy <= 1; ++oy) {
      const int y = cy + oy;
      if (y < 0 || y >= ncy) continue;
      for (int ox = -1; ox <= 1; ++ox) {
        const int x = (cx + ox + ncx) % ncx;
        for (int j = cell_head_[y * ncx + x]; j >= 0; j = cell_next_[j]) {
          if (j <= i || BothWalls(s, i, j)) continue;
          if (WithinReach(s, i, j, skin_)) candidates_.push_back(j);
        }
      }
    }
    std::sort(candidates_.begin(), candidates_.end());
    for (int j : candidates_) {
      pi.push_back(i);
      pj.push_back(j);
    }
  }

  // Carry the history: both lists are sorted by (i, j), so one merge pass.
  xi_x.assign(pi.size(), 0.0);
  xi_y.assign(pi.size(), 0.0);
  std::size_t a = 0;
  for (std::size_t b = 0; b < pi.size() && a < old_pi_.size();) {
    const long long key_old = static_cast<long long>(old_pi_[a]) * n + old_pj_[a];
    const long long key_new = static_cast<long long>(pi[b]) * n + pj[b];
    if (key_old < key_new) {
      ++a;
    } else if (key_old > key_new) {
      ++b;
    } else {
      xi_x[b] = old_xi_x_[a];
      xi_y[b] = old_xi_y_[a];
      ++a;
      ++b;
    }
  }

  std::fill(s.p.dx_build.begin(), s.p.dx_build.end(), 0.0);
  std::fill(s.p.dy_build.begin(), s.p.dy_build.end(), 0.0);
  s.max_build_displacement2 = 0.0;
  s.build_strain = 0.0;
  built_for_ = s.p.size();
  forces.resize(pi.size());
  touch_count = -1;
  ++builds_;
}

void NeighborList::SetHistory(const std::vector<int>& i, const std::vector<int>& j,
                              const std::vector<double>& hx, const std::vector<double>& hy) {
  assert(i.size() == j.size() && i.size() == hx.size() && i.size() == hy.size());
  // Entries arrive in list order (they were saved from a list), but do not rely on it.
  std::vector<std::size_t> order(i.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return i[a] != i[b] ? i[a] < i[b] : j[a] < j[b];
  });
  std::fill(xi_x.begin(), xi_x.end(), 0.0);
  std::fill(xi_y.begin(), xi_y.end(), 0.0);
  std::size_t a = 0;
  for (std::size_t b = 0; b < pi.size() && a < order.size();) {
    const std::size_t o = order[a];
    if (i[o] < pi[b] || (i[o] == pi[b] && j[o] < pj[b])) {
      ++a;
    } else if (i[o] > pi[b] || (i[o] == pi[b] && j[o] > pj[b])) {
      ++b;
    } else {
      xi_x[b] = hx[o];
      xi_y[b] = hy[o];
      ++a;
      ++b;
    }
  }
}

}  // namespace dst
