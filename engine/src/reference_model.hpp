// The plain reference implementation the fast kernel is tested against:
// array-of-structs thinking, O(N^2) pair search, a std::map for the contact
// history, and the contact-law units called one by one. Slow and obvious.
#pragma once

#include <map>
#include <utility>

#include "dst/engine/dynamics.hpp"
#include "dst/engine/state.hpp"

namespace dst {

struct TangentialHistory {
  double x = 0.0, y = 0.0;
};

class ReferenceModel {
 public:
  explicit ReferenceModel(const ForceParams& fp) : fp_(fp) {}
  // Same contract as ComputeContactForces: fills p.fx, p.fy, p.torque.
  void ComputeForces(SystemState& s);
  const std::map<std::pair<int, int>, TangentialHistory>& history() const { return history_; }

 private:
  ForceParams fp_;
  std::map<std::pair<int, int>, TangentialHistory> history_;
};

}  // namespace dst
