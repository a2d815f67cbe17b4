// First-order damped Runge-Kutta-Chebyshev (RKC1) for the overdamped equations
// dx/dt = V^a + M F(x). Their Jacobian -M K has a real, non-positive spectrum,
// which is what Chebyshev methods are built for: with s stages the stability
// interval on the negative real axis grows as s^2, so the cost per unit time
// falls about s-fold against explicit Euler (Verwer, Hundsdorfer & Sommeijer,
// Numer. Math. 57, 157 (1990); Verwer, Appl. Numer. Math. 22, 359 (1996)).
//
// The state of a step is every particle's x, y, theta, the top wall's y and the
// tangential springs xi beside the neighbour list. Every stage value is projected
// before its force evaluation (xi rotated into the tangent, zero on an open or
// frictionless contact, cut at the Coulomb cap: contact::TangentialSpring with
// dt = 0), positions stay unwrapped inside a step, and the list is rebuilt only
// between steps. docs/physics.md, "Time stepping".
#pragma once

#include <string>
#include <vector>

#include "dst/engine/dynamics.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "dst/engine/state.hpp"

namespace dst {

// The recurrence of RKC1 with s stages and damping eps (w0 = 1 + eps/s^2):
// Y_1 = Y_0 + mu_tilde[1] dt F(Y_0),
// Y_j = mu[j] Y_{j-1} + nu[j] Y_{j-2} + mu_tilde[j] dt F(Y_{j-1}),  j = 2..s
// (mu[j] + nu[j] = 1 for the first-order scheme, so Y_0 drops out).
struct RkcCoefficients {
  int stages = 0;
  double damping = 0.0;
  double w0 = 1.0, w1 = 1.0;
  // The stability bound on the negative real axis, in units of dt * lambda:
  // |R(z)| <= 1 on [-beta, 0]. Explicit Euler has beta = 2; RKC1 2 s^2 undamped.
  double beta = 2.0;
  std::vector<double> mu, nu, mu_tilde;  // indexed 1..stages (entry 0 unused)
};
RkcCoefficients MakeRkc1(int stages, double damping);

// The stability polynomial R(z) = T_s(w0 + w1 z)/T_s(w0) of the scheme, for tests.
double RkcAmplification(const RkcCoefficients& c, double z);

// Advances one RKC step from the state whose velocities (ComputeVelocities) and
// projected springs the caller has just evaluated, so that step-start sampling and
// the overlap checks see the state that starts the step. Holds its own scratch.
class RkcStepper {
 public:
  explicit RkcStepper(RkcCoefficients c) : c_(std::move(c)) {}
  const RkcCoefficients& coefficients() const { return c_; }

  // The spring rates of the evaluated state (the velocities are in s.p): call
  // after the forces (with ForceParams::store_normals) and velocities of Y_0.
  void BeginStep(const SystemState& s, const NeighborList& list);
  // Stages 1..s. fp.dt is ignored (the springs are part of the state). Returns
  // false, with *why filled, when a disk moved more than max_move (non-affine) in
  // the step: the neighbour list could have missed a contact.
  bool FinishStep(SystemState& s, NeighborList& list, ForceParams fp, const MotionParams& mp, double dt,
                  double max_move, std::string* why);
  // The largest non-affine displacement of a free disk in the last step.
  double last_max_move() const { return last_max_move_; }
  long evaluations() const { return evaluations_; }

 private:
  RkcCoefficients c_;
  std::vector<double> rate_x_, rate_y_;            // d xi / dt of the last evaluated stage
  std::vector<double> x0_, y0_;                    // Y_0 positions (displacement tracking)
  std::vector<double> px_, py_, pth_, pxi_x_, pxi_y_;  // Y_{j-2}
  double p_y_top_ = 0.0;
  double last_max_move_ = 0.0;
  long evaluations_ = 0;
};

// The spring rates d xi/dt = v_t (tangential relative velocity of the contact
// points) of every touching pair from the velocities in s.p; zero when apart.
// The fast path takes the unit normals the force pass stored (ForceParams::
// store_normals); the geometric one recomputes them from the positions, the
// reference the tests hold it to (bitwise: the same arithmetic).
void TangentialSpringRates(const SystemState& s, const NeighborList& list, std::vector<double>* rate_x,
                           std::vector<double>* rate_y);
void TangentialSpringRatesFromGeometry(const SystemState& s, const NeighborList& list,
                                       std::vector<double>* rate_x, std::vector<double>* rate_y);

}  // namespace dst
