#include "dst/engine/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(DST_HAVE_OPENMP)
#include <omp.h>
#endif

#include "dst/engine/contact_law.hpp"

namespace dst {

namespace {

// Pair pass: every pair independently (no scatter), so the loop splits across
// threads without races; the per-particle sums follow serially in a fixed order,
// which keeps results bitwise identical for any thread count. The physics is
// contact_law.hpp's, restated with selects instead of early returns for touching
// pairs; the reference model calls the readable units and the tests hold the two
// together.
struct KernelConstants {
  double lx, inv_lx, kn, kt, inv_kt, dt;
  int threads;
};

// Scalar on purpose: auto-vectorised (AVX2 gathers of 14 particle values per pair)
// this loop ran at 43 ns per particle-step on the reference scene against 33 ns
// scalar with an early exit for pairs that do not touch (A/B in one session,
// docs/performance.md). __restrict on parameters (GCC ignores it on locals) and
// noinline keep the no-alias facts that let the compiler schedule the loads.
#if defined(__clang__)
#define DST_SCALAR_KERNEL __attribute__((noinline))
#else
#define DST_SCALAR_KERNEL __attribute__((noinline, optimize("no-tree-vectorize")))
#endif
// Sums over the pairs that the fused kernel keeps instead of per-pair arrays.
struct PairSums {
  double max_rel = 0.0, sum_fn = 0.0;
  long touching = 0;
};

// kStore: write every pair's force, normal force, mu, branch and overlap to the
// pair arrays (the measurement and the threaded path need them; the per-particle
// sums follow in ScatterPairForces). Otherwise (one thread, no measurement this
// step) add each pair's force to its two disks at once, in the same pair order and
// with the same arithmetic as ScatterPairForces, so both modes give bitwise the
// same particle forces; only the history is stored per pair.
// kNormals: also write each pair's unit normal (0 when apart) to onx/ony, which
// rkc's spring-rate pass reads instead of recomputing the geometry (the same
// arithmetic, so the same bits as TangentialSpringRatesFromGeometry).
template <class Rule, bool kStore, bool kNormals>
DST_SCALAR_KERNEL PairSums PairKernel(long n_pairs, const KernelConstants c, const Rule rule, const int* __restrict pi,
                const int* __restrict pj, const double* __restrict px, const double* __restrict py,
                const double* __restrict pvx, const double* __restrict pvy,
                const double* __restrict pom, const double* __restrict prad,
                const double* __restrict pmu, double* __restrict hx, double* __restrict hy,
                double* __restrict ofx, double* __restrict ofy, double* __restrict ocross,
                double* __restrict ofn, double* __restrict omu, double* __restrict obx,
                double* __restrict oby, double* __restrict orel, double* __restrict sfx,
                double* __restrict sfy, double* __restrict storque, double* __restrict onx,
                double* __restrict ony) {
  const double lx = c.lx, inv_lx = c.inv_lx, kn = c.kn, kt = c.kt, inv_kt = c.inv_kt, dt = c.dt;
  PairSums sums;
  for (long k = 0; k < n_pairs; ++k) {
    const int i = pi[k], j = pj[k];
    double dx = px[j] - px[i];
    dx -= lx * std::nearbyint(dx * inv_lx);
    const double dy = py[j] - py[i];
    const double ri = prad[i], rj = prad[j];
    const double reach = ri + rj;
    const double r2 = dx * dx + dy * dy;
    const bool touching = r2 < reach * reach;
    if (!touching) {  // about a third of the list: no force and no memory
      hx[k] = hy[k] = 0.0;
      if constexpr (kNormals) onx[k] = ony[k] = 0.0;
      if constexpr (kStore) {
        ofx[k] = ofy[k] = ocross[k] = ofn[k] = omu[k] = orel[k] = 0.0;
        obx[k] = dx;
        oby[k] = dy;
      }
      continue;
    }
    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / r;
    const double nx = dx * inv_r, ny = dy * inv_r;  // unit normal from i to j
    if constexpr (kNormals) {
      onx[k] = nx;
      ony[k] = ny;
    }
    const double overlap = touching ? reach - r : 0.0;
    const double fn = kn * overlap;  // contact::NormalForce
    const double mu_ij = touching ? rule(fn, pmu[i], pmu[j]) : 0.0;
    // Velocity of i's contact point relative to j's (omega x r in 2D: omega (-r_y, r_x)).
    const double vrx = (pvx[i] - pom[i] * ri * ny) - (pvx[j] + pom[j] * rj * ny);
    const double vry = (pvy[i] + pom[i] * ri * nx) - (pvy[j] - pom[j] * rj * nx);
    const double vn = vrx * nx + vry * ny;
    const double vtx = vrx - vn * nx, vty = vry - vn * ny;
    // contact::TangentialSpring: (a) rotate the spring into the tangent keeping |xi|.
    // In 2D the tangent is t = (-ny, nx), so the projection of xi onto it, rescaled
    // to |xi|, is sign(xi . t) |xi| t: one square root and no division, where the
    // readable form (project, then scale by sqrt(|xi|^2 / |xi_t|^2)) needs both on
    // the critical path (the divider was ~25 % of this loop, perf annotate). Equal
    // up to rounding; FastVsReference holds the two together.
    const double ox = hx[k], oy = hy[k];
    const double along_t = oy * nx - ox * ny;
    const double len = std::sqrt(ox * ox + oy * oy);
    const double signed_len = along_t > 0.0 ? len : along_t < 0.0 ? -len : 0.0;
    // (b) integrate the tangential velocity,
    double xi_x = -signed_len * ny + vtx * dt;
    double xi_y = signed_len * nx + vty * dt;
    // (c) cap at mu f_n (slip rescales the spring); frictional only while mu_ij > 0.
    const bool frictional = (mu_ij > 0.0) & (kt > 0.0);  // no short-circuit: no branch
    double ftx = -kt * xi_x, fty = -kt * xi_y;
    const double ft2 = ftx * ftx + fty * fty;
    const double cap = mu_ij * fn;
    const bool slides = ft2 > cap * cap;
    const double slip = slides ? cap / std::sqrt(ft2) : 1.0;
    ftx *= slip;
    fty *= slip;
    xi_x = slides ? -ftx * inv_kt : xi_x;
    xi_y = slides ? -fty * inv_kt : xi_y;
    ftx = frictional ? ftx : 0.0;
    fty = frictional ? fty : 0.0;
    hx[k] = frictional ? xi_x : 0.0;  // frictionless or apart: no memory
    hy[k] = frictional ? xi_y : 0.0;
    const double fx = -fn * nx + ftx;
    const double fy = -fn * ny + fty;
    const double cross = nx * fty - ny * ftx;
    const double rel = overlap / reach;
    if constexpr (kStore) {
      ofx[k] = fx;
      ofy[k] = fy;
      ocross[k] = cross;
      ofn[k] = fn;
      omu[k] = mu_ij;
      obx[k] = dx;
      oby[k] = dy;
      orel[k] = rel;
    } else {
      sfx[i] += fx;
      sfy[i] += fy;
      sfx[j] -= fx;
      sfy[j] -= fy;
      storque[i] += ri * cross;
      storque[j] += rj * cross;
      sums.max_rel = std::max(sums.max_rel, rel);
      sums.sum_fn += fn;
      sums.touching += fn > 0.0 ? 1 : 0;
    }
  }
  return sums;
}

// The per-particle sums of the stored pair forces, serially in pair order (so the
// result does not depend on how the pair pass was split across threads).
PairSums ScatterPairForces(Particles& p, const NeighborList& list) {
  const PairForces& f = list.forces;
  const std::size_t n_pairs = list.size();
  for (std::size_t k = 0; k < n_pairs; ++k) {
    const int i = list.pi[k], j = list.pj[k];
    p.fx[i] += f.fx[k];
    p.fy[i] += f.fy[k];
    p.fx[j] -= f.fx[k];
    p.fy[j] -= f.fy[k];
    p.torque[i] += p.radius[i] * f.cross[k];
    p.torque[j] += p.radius[j] * f.cross[k];
  }
  PairSums sums;
  for (std::size_t k = 0; k < n_pairs; ++k) {
    sums.max_rel = std::max(sums.max_rel, f.rel_overlap[k]);
    sums.sum_fn += f.fn[k];
    sums.touching += f.fn[k] > 0.0 ? 1 : 0;
  }
  return sums;
}

template <class Rule>
PairSums PairPass(SystemState& s, NeighborList& list, const ForceParams& fp, const Rule& rule) {
  Particles& p = s.p;
  PairForces& o = list.forces;
  const KernelConstants c{s.lx, 1.0 / s.lx, fp.kn, fp.kt, fp.kt > 0.0 ? 1.0 / fp.kt : 0.0, fp.dt,
                          fp.threads};
  const long n = static_cast<long>(list.size());
  if (fp.store_normals) {
    list.normal_x.resize(list.size());
    list.normal_y.resize(list.size());
  }
  if (!fp.keep_pair_forces && fp.threads <= 1) {
    auto fused = [&](auto kernel) {
      return kernel(n, c, rule, list.pi.data(), list.pj.data(), p.x.data(), p.y.data(), p.vx.data(),
                    p.vy.data(), p.omega.data(), p.radius.data(), p.mu.data(), list.xi_x.data(),
                    list.xi_y.data(), nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr,
                    p.fx.data(), p.fy.data(), p.torque.data(), list.normal_x.data(), list.normal_y.data());
    };
    return fp.store_normals ? fused(PairKernel<Rule, false, true>) : fused(PairKernel<Rule, false, false>);
  }
  // Each thread runs the same kernel on its own contiguous pair range (an omp-for
  // around the loop would outline it and lose the no-alias facts).
  auto run = [&](long begin, long end) {
    (fp.store_normals ? PairKernel<Rule, true, true> : PairKernel<Rule, true, false>)(end - begin, c, rule, list.pi.data() + begin, list.pj.data() + begin,
                           p.x.data(), p.y.data(), p.vx.data(), p.vy.data(), p.omega.data(),
                           p.radius.data(), p.mu.data(), list.xi_x.data() + begin,
                           list.xi_y.data() + begin, o.fx.data() + begin, o.fy.data() + begin,
                           o.cross.data() + begin, o.fn.data() + begin, o.mu.data() + begin,
                           o.bx.data() + begin, o.by.data() + begin, o.rel_overlap.data() + begin,
                           nullptr, nullptr, nullptr, fp.store_normals ? list.normal_x.data() + begin : nullptr,
                           fp.store_normals ? list.normal_y.data() + begin : nullptr);
  };
#if defined(DST_HAVE_OPENMP)
  if (fp.threads > 1) {
#pragma omp parallel num_threads(fp.threads)
    {
      const long t = omp_get_thread_num(), nt = omp_get_num_threads();
      run(n * t / nt, n * (t + 1) / nt);
    }
  } else {
    run(0, n);
  }
#else
  run(0, n);
#endif
  return ScatterPairForces(p, list);
}

}  // namespace

ForceStats ComputeContactForces(SystemState& s, NeighborList& list, const ForceParams& fp) {
  Particles& p = s.p;
  std::fill(p.fx.begin(), p.fx.end(), 0.0);
  std::fill(p.fy.begin(), p.fy.end(), 0.0);
  std::fill(p.torque.begin(), p.torque.end(), 0.0);
  const PairSums sums =
      contact::WithFrictionRule(fp.model, fp.mu, fp.critical_load, [&](auto rule) { return PairPass(s, list, fp, rule); });
  ForceStats stats;
  // NaN anywhere must surface: std::max drops it, so test the sum too.
  stats.max_rel_overlap =
      std::isfinite(sums.sum_fn) ? sums.max_rel : std::numeric_limits<double>::quiet_NaN();
  stats.sum_overlap = sums.sum_fn / fp.kn;
  stats.touching = sums.touching;
  return stats;
}

void LocateWorstOverlap(const NeighborList& list, int* i, int* j) {
  double worst = -1.0;
  *i = *j = -1;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const double rel = list.forces.rel_overlap[k];
    if (!(rel <= worst)) {  // NaN wins
      worst = rel;
      *i = list.pi[k];
      *j = list.pj[k];
      if (std::isnan(rel)) return;
    }
  }
}

namespace {
// Overdamped balance: zeta (V - V^a) = F_contact, zeta_rot (omega - Omega^a) = T.
// A function of its own so that __restrict (ignored by GCC on locals) lets the loop
// vectorise; divisions are exact in IEEE arithmetic, so the result is the same bits.
void FreeDiskVelocities(int n, double gammadot, double y_mid, double drain, double y_bottom,
                        const double* __restrict y, const double* __restrict fx,
                        const double* __restrict fy, const double* __restrict torque,
                        const double* __restrict zeta, const double* __restrict zeta_rot,
                        double* __restrict vx, double* __restrict vy, double* __restrict omega) {
  for (int k = 0; k < n; ++k) {
    vx[k] = gammadot * (y[k] - y_mid) + fx[k] / zeta[k];
    vy[k] = drain * (y[k] - y_bottom) + fy[k] / zeta[k];
    omega[k] = -0.5 * gammadot + torque[k] / zeta_rot[k];
  }
}
}  // namespace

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
  FreeDiskVelocities(s.n_free, mp.gammadot, y_mid, drain, s.y_bottom, p.y.data(), p.fx.data(),
                     p.fy.data(), p.torque.data(), p.zeta.data(), p.zeta_rot.data(), p.vx.data(),
                     p.vy.data(), p.omega.data());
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
  // One fused pass over the free disks: move, wrap, track the non-affine
  // displacement since the last list build and the largest non-affine speed.
  Particles& p = s.p;
  const double y_mid_before = s.y_mid();
  const double lx = s.lx, inv_lx = 1.0 / lx, gd = mp.gammadot;
  double* __restrict x = p.x.data();
  double* __restrict y = p.y.data();
  double* __restrict th = p.theta.data();
  double* __restrict ddx = p.dx_build.data();
  double* __restrict ddy = p.dy_build.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict om = p.omega.data();
  const int n = s.total();
  double max_nonaffine2 = 0.0, max_disp2 = s.max_build_displacement2;
  for (int k = 0; k < n; ++k) {
    const double ux = vx[k] - gd * (y[k] - y_mid_before);
    const double nonaffine2 = k < s.n_free ? ux * ux + vy[k] * vy[k] : 0.0;
    max_nonaffine2 = std::max(max_nonaffine2, nonaffine2);
    double xn = x[k] + vx[k] * dt;
    xn -= lx * std::floor(xn * inv_lx);
    x[k] = xn;
    y[k] += vy[k] * dt;
    th[k] += om[k] * dt;
    ddx[k] += ux * dt;
    ddy[k] += vy[k] * dt;
    max_disp2 = std::max(max_disp2, ddx[k] * ddx[k] + ddy[k] * ddy[k]);
  }
  s.max_build_displacement2 = max_disp2;
  s.build_strain += gd * dt;
  s.y_top += s.v_top * dt;
  return std::sqrt(max_nonaffine2) * dt;
}

}  // namespace dst
