#include "disk_order.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>

namespace dst {

std::vector<int> FreeDiskPositionOrder(const SystemState& s) {
  std::vector<int> order(static_cast<std::size_t>(s.n_free));
  std::iota(order.begin(), order.end(), 0);
  const auto row = [&](int k) { return static_cast<long>(std::floor((s.p.y[k] - s.y_bottom) / 1.0)); };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const long ra = row(a), rb = row(b);
    return ra != rb ? ra < rb : s.p.x[a] < s.p.x[b];
  });
  return order;
}

void PermuteFreeDisks(SystemState& s, const std::vector<int>& order, bool keep_labels) {
  assert(static_cast<int>(order.size()) == s.n_free);
  assert(s.p.id.empty() || s.p.id.size() == s.p.size());
  if (keep_labels && s.p.id.empty()) {
    s.p.id.resize(s.p.size());
    std::iota(s.p.id.begin(), s.p.id.end(), 0);
  }
  Particles sorted = s.p;
  for (std::size_t to = 0; to < order.size(); ++to) {
    const auto from = static_cast<std::size_t>(order[to]);
    for (auto member : {&Particles::x, &Particles::y, &Particles::theta, &Particles::vx, &Particles::vy,
                        &Particles::omega, &Particles::radius, &Particles::zeta, &Particles::zeta_rot,
                        &Particles::mu, &Particles::fx, &Particles::fy, &Particles::torque,
                        &Particles::dx_build, &Particles::dy_build})
      (sorted.*member)[to] = (s.p.*member)[from];
    sorted.kind[to] = s.p.kind[from];
    if (!s.p.id.empty()) sorted.id[to] = s.p.id[from];
  }
  s.p = std::move(sorted);
}

void ResortFreeDisks(SystemState& s, NeighborList& list) { ReorderFreeDisks(s, list, FreeDiskPositionOrder(s)); }

void ReorderFreeDisks(SystemState& s, NeighborList& list, const std::vector<int>& order) {
  // new index of each present index (walls keep theirs)
  std::vector<int> moved_to(static_cast<std::size_t>(s.total()));
  std::iota(moved_to.begin(), moved_to.end(), 0);
  for (std::size_t t = 0; t < order.size(); ++t) moved_to[static_cast<std::size_t>(order[t])] = static_cast<int>(t);
  std::vector<int> hi, hj;
  std::vector<double> hx, hy;
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (list.xi_x[k] == 0.0 && list.xi_y[k] == 0.0) continue;  // no spring to carry
    int a = moved_to[static_cast<std::size_t>(list.pi[k])], b = moved_to[static_cast<std::size_t>(list.pj[k])];
    // The list keeps i < j, and the spring of (j, i) is minus that of (i, j).
    const double sign = a < b ? 1.0 : -1.0;
    if (a > b) std::swap(a, b);
    hi.push_back(a);
    hj.push_back(b);
    hx.push_back(sign * list.xi_x[k]);
    hy.push_back(sign * list.xi_y[k]);
  }
  PermuteFreeDisks(s, order, /*keep_labels=*/true);
  list.Build(s);
  list.SetHistory(hi, hj, hx, hy);
}

std::vector<int> SlotOfLabel(const Particles& p) {
  std::vector<int> slot(p.size());
  if (p.id.empty()) {
    std::iota(slot.begin(), slot.end(), 0);
    return slot;
  }
  for (std::size_t k = 0; k < p.size(); ++k) slot[static_cast<std::size_t>(p.id[k])] = static_cast<int>(k);
  return slot;
}

}  // namespace dst
