#include "rkc.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace dst {

namespace {
// Chebyshev polynomials of the first kind and their derivatives at w:
// T_0 = 1, T_1 = w, T_j = 2 w T_{j-1} - T_{j-2}.
void Chebyshev(int s, double w, std::vector<double>* t, std::vector<double>* dt) {
  t->assign(s + 1, 0.0);
  dt->assign(s + 1, 0.0);
  (*t)[0] = 1.0;
  (*dt)[0] = 0.0;
  if (s >= 1) {
    (*t)[1] = w;
    (*dt)[1] = 1.0;
  }
  for (int j = 2; j <= s; ++j) {
    (*t)[j] = 2.0 * w * (*t)[j - 1] - (*t)[j - 2];
    (*dt)[j] = 2.0 * (*t)[j - 1] + 2.0 * w * (*dt)[j - 1] - (*dt)[j - 2];
  }
}
}  // namespace

namespace {
// One Chebyshev stage of one state array: Y_j = a Y_{j-1} + b Y_{j-2} + h F(Y_{j-1}),
// with Y_{j-1} kept as the next stage's Y_{j-2}. A function of its own so that
// __restrict lets it vectorise (inline, GCC found no vector type for the loads);
// the same expression in the same order, so the same bits.
void ChebyshevStage(std::size_t n, double a, double b, double h, double* __restrict y, double* __restrict previous,
                    const double* __restrict rate) {
  for (std::size_t k = 0; k < n; ++k) {
    const double now = y[k];
    y[k] = a * now + b * previous[k] + h * rate[k];
    previous[k] = now;
  }
}
}  // namespace

RkcCoefficients MakeRkc1(int stages, double damping) {
  if (stages < 1 || !(damping >= 0.0)) throw std::invalid_argument("MakeRkc1: stages >= 1, damping >= 0");
  RkcCoefficients c;
  c.stages = stages;
  c.damping = damping;
  const double s2 = static_cast<double>(stages) * stages;
  c.w0 = 1.0 + damping / s2;
  std::vector<double> t, dt;
  Chebyshev(stages, c.w0, &t, &dt);
  c.w1 = t[stages] / dt[stages];
  // R(z) = T_s(w0 + w1 z)/T_s(w0) stays in [-1, 1]/T_s(w0) while w0 + w1 z >= -1.
  c.beta = (1.0 + c.w0) / c.w1;
  c.mu.assign(stages + 1, 0.0);
  c.nu.assign(stages + 1, 0.0);
  c.mu_tilde.assign(stages + 1, 0.0);
  // b_j = 1/T_j(w0) makes every stage Y_j = T_j(w0 + w1 dt lambda)/T_j(w0) Y_0 on
  // y' = lambda y (Verwer 1996, Eq. 2.5 with first-order b_j).
  auto b = [&](int j) { return 1.0 / t[j]; };
  c.mu_tilde[1] = c.w1 * b(1);
  for (int j = 2; j <= stages; ++j) {
    c.mu[j] = 2.0 * c.w0 * b(j) / b(j - 1);
    c.nu[j] = -b(j) / b(j - 2);
    c.mu_tilde[j] = 2.0 * c.w1 * b(j) / b(j - 1);
  }
  return c;
}

double RkcAmplification(const RkcCoefficients& c, double z) {
  std::vector<double> t, dt, t0, dt0;
  Chebyshev(c.stages, c.w0 + c.w1 * z, &t, &dt);
  Chebyshev(c.stages, c.w0, &t0, &dt0);
  return t[c.stages] / t0[c.stages];
}

void TangentialSpringRates(const SystemState& s, const NeighborList& list, std::vector<double>* rate_x,
                           std::vector<double>* rate_y) {
  const std::size_t m = list.size();
  // A programmer error (the force pass ran without ForceParams::store_normals),
  // checked in release builds too: reading past the normals would be silent.
  if (list.normal_x.size() != m || list.normal_y.size() != m)
    throw std::logic_error("TangentialSpringRates: the force pass did not store the pair normals");
  rate_x->resize(m);
  rate_y->resize(m);
  const double* __restrict vx = s.p.vx.data();
  const double* __restrict vy = s.p.vy.data();
  const double* __restrict om = s.p.omega.data();
  const double* __restrict rad = s.p.radius.data();
  const double* __restrict nxs = list.normal_x.data();
  const double* __restrict nys = list.normal_y.data();
  double* __restrict rx = rate_x->data();
  double* __restrict ry = rate_y->data();
  const auto rate_of_pair = [&](std::size_t k, double nx, double ny) {
    const int i = list.pi[k], j = list.pj[k];
    const double ri = rad[i], rj = rad[j];
    const double vrx = (vx[i] - om[i] * ri * ny) - (vx[j] + om[j] * rj * ny);
    const double vry = (vy[i] + om[i] * ri * nx) - (vy[j] - om[j] * rj * nx);
    const double vn = vrx * nx + vry * ny;
    rx[k] = vrx - vn * nx;
    ry[k] = vry - vn * ny;
  };
  if (list.touch_count >= 0) {
    // The force pass gathered the touching pairs (the ones with a normal): visit
    // those alone instead of branching on every pair, as the kernel does; about a
    // third of the list is apart, in no order a predictor follows (perf: this pass
    // was 11 % of an rkc run at J = 1e-5). The same arithmetic: the same bits.
    std::fill(rx, rx + m, 0.0);
    std::fill(ry, ry + m, 0.0);
    const int* touching = list.touch_k.data();
    for (long q = 0; q < list.touch_count; ++q) {
      const auto k = static_cast<std::size_t>(touching[q]);
      rate_of_pair(k, nxs[k], nys[k]);
    }
    return;
  }
  for (std::size_t k = 0; k < m; ++k) {
    const double nx = nxs[k], ny = nys[k];
    if (nx == 0.0 && ny == 0.0) {  // apart (a unit normal is never zero)
      rx[k] = ry[k] = 0.0;
      continue;
    }
    rate_of_pair(k, nx, ny);
  }
}

void TangentialSpringRatesFromGeometry(const SystemState& s, const NeighborList& list,
                                       std::vector<double>* rate_x, std::vector<double>* rate_y) {
  const Particles& p = s.p;
  const std::size_t m = list.size();
  rate_x->resize(m);
  rate_y->resize(m);
  const double lx = s.lx, inv_lx = 1.0 / s.lx;
  for (std::size_t k = 0; k < m; ++k) {
    const int i = list.pi[k], j = list.pj[k];
    double dx = p.x[j] - p.x[i];
    dx -= lx * std::nearbyint(dx * inv_lx);  // positions are unwrapped inside a step
    const double dy = p.y[j] - p.y[i];
    const double ri = p.radius[i], rj = p.radius[j];
    const double r2 = dx * dx + dy * dy;
    if (!(r2 < (ri + rj) * (ri + rj))) {
      (*rate_x)[k] = (*rate_y)[k] = 0.0;
      continue;
    }
    const double inv_r = 1.0 / std::sqrt(r2);  // as the kernel: r = sqrt(r2), then 1/r
    const double nx = dx * inv_r, ny = dy * inv_r;
    // The same relative contact-point velocity as the force kernel (contact_law.hpp).
    const double vrx = (p.vx[i] - p.omega[i] * ri * ny) - (p.vx[j] + p.omega[j] * rj * ny);
    const double vry = (p.vy[i] + p.omega[i] * ri * nx) - (p.vy[j] - p.omega[j] * rj * nx);
    const double vn = vrx * nx + vry * ny;
    (*rate_x)[k] = vrx - vn * nx;
    (*rate_y)[k] = vry - vn * ny;
  }
}

void RkcStepper::BeginStep(const SystemState& s, const NeighborList& list) {
  TangentialSpringRates(s, list, &rate_x_, &rate_y_);
  ++evaluations_;
}

bool RkcStepper::FinishStep(SystemState& s, NeighborList& list, ForceParams fp, const MotionParams& mp,
                            double dt, double max_move, std::string* why) {
  Particles& p = s.p;
  const int n = s.total();
  const std::size_t m = list.size();
  // Y_0, kept as Y_{j-2} for stage 2 and for the displacement of the whole step.
  x0_ = p.x;
  y0_ = p.y;
  px_ = p.x;
  py_ = p.y;
  pth_ = p.theta;
  pxi_x_ = list.xi_x;
  pxi_y_ = list.xi_y;
  p_y_top_ = s.y_top;
  const double y_mid_start = s.y_mid();
  // Stage 1: Y_1 = Y_0 + mu_tilde_1 dt F(Y_0), F(Y_0) evaluated by the caller.
  {
    const double h = c_.mu_tilde[1] * dt;
    for (int k = 0; k < n; ++k) {
      p.x[k] += h * p.vx[k];
      p.y[k] += h * p.vy[k];
      p.theta[k] += h * p.omega[k];
    }
    for (std::size_t k = 0; k < m; ++k) {
      list.xi_x[k] += h * rate_x_[k];
      list.xi_y[k] += h * rate_y_[k];
    }
    s.y_top += h * s.v_top;
  }
  // The springs are state: the kernel only projects them (dt = 0) and takes
  // their force; it does not integrate them.
  fp.dt = 0.0;
  fp.keep_pair_forces = false;
  fp.store_normals = true;
  for (int j = 2; j <= c_.stages; ++j) {
    ComputeContactForces(s, list, fp);  // F(Y_{j-1}), with Y_{j-1}'s springs projected
    ComputeVelocities(s, mp);
    TangentialSpringRates(s, list, &rate_x_, &rate_y_);
    ++evaluations_;
    const double a = c_.mu[j], b = c_.nu[j], h = c_.mu_tilde[j] * dt;
    const auto disks = static_cast<std::size_t>(n);
    ChebyshevStage(disks, a, b, h, p.x.data(), px_.data(), p.vx.data());
    ChebyshevStage(disks, a, b, h, p.y.data(), py_.data(), p.vy.data());
    ChebyshevStage(disks, a, b, h, p.theta.data(), pth_.data(), p.omega.data());
    ChebyshevStage(m, a, b, h, list.xi_x.data(), pxi_x_.data(), rate_x_.data());
    ChebyshevStage(m, a, b, h, list.xi_y.data(), pxi_y_.data(), rate_y_.data());
    const double yt = s.y_top;
    s.y_top = a * yt + b * p_y_top_ + h * s.v_top;
    p_y_top_ = yt;
  }
  // Displacement since the list build, as AdvanceEuler tracks it: the step's
  // displacement minus the affine flow at the disk's mean height.
  const double y_mid_avg = 0.5 * (y_mid_start + s.y_mid());
  const double gd_dt = mp.gammadot * dt;
  const double lx = s.lx, inv_lx = 1.0 / lx;
  double max_disp2 = s.max_build_displacement2, max_move2 = 0.0;
  int worst = -1;
  for (int k = 0; k < n; ++k) {
    const double dy = p.y[k] - y0_[k];
    const double ux = (p.x[k] - x0_[k]) - gd_dt * (0.5 * (p.y[k] + y0_[k]) - y_mid_avg);
    if (k < s.n_free && ux * ux + dy * dy > max_move2) {
      max_move2 = ux * ux + dy * dy;
      worst = k;
    }
    p.dx_build[k] += ux;
    p.dy_build[k] += dy;
    max_disp2 = std::max(max_disp2, p.dx_build[k] * p.dx_build[k] + p.dy_build[k] * p.dy_build[k]);
    p.x[k] -= lx * std::floor(p.x[k] * inv_lx);
  }
  s.max_build_displacement2 = max_disp2;
  s.build_strain += gd_dt;
  last_max_move_ = std::sqrt(max_move2);
  if (!(last_max_move_ <= max_move)) {
    if (why)
      *why = fmt::format(
          "disk {} moved {:.3g} d (non-affine) in one rkc step, more than {:.3g} d (a quarter of the "
          "neighbour-list skin): the step is too large for this state (lower run.dt_factor or run.rkc_stages)",
          worst, last_max_move_, max_move);
    return false;
  }
  return true;
}

}  // namespace dst
