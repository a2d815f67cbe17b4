#include "dst/engine/dynamics.hpp"

#include <algorithm>
#include <cmath>

#include "dst/engine/contact_law.hpp"

namespace dst {

namespace {

// Pair pass: every pair independently (no scatter), so the loop vectorises and
// splits across threads without races; the per-particle sums follow serially in
// a fixed order, which keeps results bitwise identical for any thread count.
template <class Rule>
void PairPass(const SystemState& s, NeighborList& list, const ForceParams& fp, const Rule& rule) {
  const Particles& p = s.p;
  PairForces& out = list.forces;
  const int* __restrict pi = list.pi.data();
  const int* __restrict pj = list.pj.data();
  double* __restrict hx = list.xi_x.data();
  double* __restrict hy = list.xi_y.data();
  const double lx = s.lx;
  const double inv_lx = 1.0 / lx;
  const long n_pairs = static_cast<long>(list.size());
#if defined(DST_HAVE_OPENMP)
#pragma omp parallel for schedule(static) num_threads(fp.threads) if (fp.threads > 1)
#endif
  for (long k = 0; k < n_pairs; ++k) {
    const int i = pi[k], j = pj[k];
    double dx = p.x[j] - p.x[i];
    dx -= lx * std::nearbyint(dx * inv_lx);
    const double dy = p.y[j] - p.y[i];
    const double ri = p.radius[i], rj = p.radius[j];
    const double reach = ri + rj;
    const double r2 = dx * dx + dy * dy;
    out.bx[k] = dx;
    out.by[k] = dy;
    if (r2 >= reach * reach) {
      // Not touching: no force and no memory.
      hx[k] = 0.0;
      hy[k] = 0.0;
      out.fx[k] = out.fy[k] = out.cross[k] = out.fn[k] = out.mu[k] = 0.0;
      continue;
    }
    const double r = std::sqrt(r2);
    const double nx = dx / r, ny = dy / r;  // unit normal from i to j
    const double overlap = reach - r;
    const double fn = contact::NormalForce(fp.kn, overlap);
    const double mu_ij = rule(fn, p.mu[i], p.mu[j]);
    // Velocity of i's contact point relative to j's (omega x r in 2D: omega (-r_y, r_x)).
    const double vrx = (p.vx[i] - p.omega[i] * ri * ny) - (p.vx[j] + p.omega[j] * rj * ny);
    const double vry = (p.vy[i] + p.omega[i] * ri * nx) - (p.vy[j] - p.omega[j] * rj * nx);
    const double vn = vrx * nx + vry * ny;
    const double vtx = vrx - vn * nx, vty = vry - vn * ny;
    const contact::TangentialResult t =
        contact::TangentialSpring(hx[k], hy[k], nx, ny, vtx, vty, fp.dt, fp.kt, mu_ij, fn);
    out.fx[k] = -fn * nx + t.ftx;
    out.fy[k] = -fn * ny + t.fty;
    out.cross[k] = nx * t.fty - ny * t.ftx;
    out.fn[k] = fn;
    out.mu[k] = mu_ij;
  }
}

}  // namespace

ForceStats ComputeContactForces(SystemState& s, NeighborList& list, const ForceParams& fp) {
  switch (fp.model) {
    case FrictionModel::kFrictionless:
      PairPass(s, list, fp, contact::FrictionlessRule{});
      break;
    case FrictionModel::kConstant:
      PairPass(s, list, fp, contact::ConstantRule{fp.mu});
      break;
    case FrictionModel::kCriticalLoad:
      PairPass(s, list, fp, contact::CriticalLoadRule{fp.mu, fp.fcl});
      break;
    case FrictionModel::kBinary:
      PairPass(s, list, fp, contact::BinaryRule{});
      break;
  }
  Particles& p = s.p;
  std::fill(p.fx.begin(), p.fx.end(), 0.0);
  std::fill(p.fy.begin(), p.fy.end(), 0.0);
  std::fill(p.torque.begin(), p.torque.end(), 0.0);
  ForceStats stats;
  const PairForces& f = list.forces;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const int i = list.pi[k], j = list.pj[k];
    p.fx[i] += f.fx[k];
    p.fy[i] += f.fy[k];
    p.fx[j] -= f.fx[k];
    p.fy[j] -= f.fy[k];
    p.torque[i] += p.radius[i] * f.cross[k];
    p.torque[j] += p.radius[j] * f.cross[k];
    if (f.fn[k] > 0.0) {
      const double overlap = f.fn[k] / fp.kn;
      const double rel = overlap / (p.radius[i] + p.radius[j]);
      stats.sum_overlap += overlap;
      ++stats.touching;
      if (rel > stats.max_rel_overlap) {
        stats.max_rel_overlap = rel;
        stats.worst_i = i;
        stats.worst_j = j;
      }
    }
  }
  return stats;
}

void ComputeVelocities(SystemState& s, const MotionParams& mp) {
  Particles& p = s.p;
  const double y_mid = s.y_mid();
  const double gap = s.gap();
  // Top wall: pressure control balances the wall's contact force against the load
  // through the wall's own drag (sum of its disks' Stokes drags).
  double top_force_y = 0.0;
  for (int k = s.first_top(); k < s.total(); ++k) top_force_y += p.fy[k];
  switch (mp.wall) {
    case WallMotion::kFixedGap: s.v_top = 0.0; break;
    case WallMotion::kPressureLoad: s.v_top = (top_force_y - mp.load) / mp.zeta_wall; break;
    case WallMotion::kConstantSpeed: s.v_top = mp.wall_speed; break;
  }
  const double drain = mp.drained ? s.v_top / gap : 0.0;
  for (int k = 0; k < s.n_free; ++k) {
    // Overdamped balance: zeta (V - V^a) = F_contact, zeta_rot (omega - Omega^a) = T.
    p.vx[k] = mp.gammadot * (p.y[k] - y_mid) + p.fx[k] / p.zeta[k];
    p.vy[k] = drain * (p.y[k] - s.y_bottom) + p.fy[k] / p.zeta[k];
    p.omega[k] = -0.5 * mp.gammadot + p.torque[k] / p.zeta_rot[k];
  }
  // Wall disks are glued to their wall, which moves with the affine flow at its height.
  const double v_bottom_x = mp.gammadot * (s.y_bottom - y_mid);
  const double v_top_x = mp.gammadot * (s.y_top - y_mid);
  for (int k = s.first_bottom(); k < s.first_top(); ++k) {
    p.vx[k] = v_bottom_x;
    p.vy[k] = 0.0;
    p.omega[k] = 0.0;
  }
  for (int k = s.first_top(); k < s.total(); ++k) {
    p.vx[k] = v_top_x;
    p.vy[k] = s.v_top;
    p.omega[k] = 0.0;
  }
}

double AdvanceEuler(SystemState& s, const MotionParams& mp, double dt) {
  ComputeVelocities(s, mp);
  Particles& p = s.p;
  const double y_mid = s.y_mid();
  double max_nonaffine2 = 0.0;
  for (int k = 0; k < s.n_free; ++k) {
    const double ux = p.vx[k] - mp.gammadot * (p.y[k] - y_mid);
    const double uy = p.vy[k];
    max_nonaffine2 = std::max(max_nonaffine2, ux * ux + uy * uy);
  }
  const int n = s.total();
  for (int k = 0; k < n; ++k) {
    double x = p.x[k] + p.vx[k] * dt;
    x -= s.lx * std::floor(x / s.lx);
    p.x[k] = x;
    p.y[k] += p.vy[k] * dt;
    p.theta[k] += p.omega[k] * dt;
  }
  s.y_top += s.v_top * dt;
  return std::sqrt(max_nonaffine2) * dt;
}

}  // namespace dst
