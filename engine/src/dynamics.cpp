#include "dst/engine/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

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
  long gathered = 0;  // pairs pass 1 found touching (NeighborList::touch_count)
};

// Pairs per block of the force pass. Pass 1 gathers one block's touching pairs into
// scratch and pass 2 applies the force law to them before the next block starts, so
// the scratch (three doubles a pair: 12 KB) and the block's list entries and springs,
// which both passes read, are still in L1 (48 KB a core here) when pass 2 reads
// them. Over the whole list at once, the scratch alone was ~1 MB at 16 384 disks,
// a core's whole L2. Each disk's force is still summed in list order.
constexpr long kPairBlock = 512;

// Pass 1 of the pair kernel over the pairs [begin, end): which pairs touch. About a
// third of the list does not, in no pattern a branch predictor can follow, so
// instead of branching on each pair the touching ones are gathered (the list index
// into touch_k, the geometry into the block's scratch, without a branch: the slot is
// written always and kept only when the pair touches) and PairKernel runs over them
// alone. Pairs apart get no force and no memory here. Returns how many touch.
template <bool kStore, bool kNormals>
DST_SCALAR_KERNEL long GatherTouchingPairs(long begin, long end, const KernelConstants c, const int* __restrict pi,
                                           const int* __restrict pj, const double* __restrict px,
                                           const double* __restrict py, const double* __restrict prad,
                                           double* __restrict hx, double* __restrict hy, double* __restrict ofx,
                                           double* __restrict ofy, double* __restrict ocross, double* __restrict ofn,
                                           double* __restrict omu, double* __restrict obx, double* __restrict oby,
                                           double* __restrict orel, double* __restrict onx, double* __restrict ony,
                                           int* __restrict touch_k, double* __restrict touch_dx,
                                           double* __restrict touch_dy, double* __restrict touch_r2) {
  const double lx = c.lx, inv_lx = c.inv_lx;
  long n_touching = 0;
  for (long k = begin; k < end; ++k) {
    const int i = pi[k], j = pj[k];
    double dx = px[j] - px[i];
    dx -= lx * std::nearbyint(dx * inv_lx);
    const double dy = py[j] - py[i];
    const double reach = prad[i] + prad[j];
    const double r2 = dx * dx + dy * dy;
    const bool touching = r2 < reach * reach;
    touch_k[n_touching] = static_cast<int>(k);
    touch_dx[n_touching] = dx;
    touch_dy[n_touching] = dy;
    touch_r2[n_touching] = r2;
    n_touching += touching ? 1 : 0;
    // the touching pairs' entries are overwritten by PairKernel
    hx[k] = touching ? hx[k] : 0.0;
    hy[k] = touching ? hy[k] : 0.0;
    if constexpr (kNormals) onx[k] = ony[k] = 0.0;
    if constexpr (kStore) {
      ofx[k] = ofy[k] = ocross[k] = ofn[k] = omu[k] = orel[k] = 0.0;
      obx[k] = dx;
      oby[k] = dy;
    }
  }
  return n_touching;
}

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
                double* __restrict ony, int* __restrict touch_k) {
  const double kn = c.kn, kt = c.kt, inv_kt = c.inv_kt, dt = c.dt;
  PairSums sums;
  // The geometry of one block's touching pairs; their list indices go to touch_k,
  // which keeps all of them in list order for rkc's spring-rate pass.
  double block_dx[kPairBlock], block_dy[kPairBlock], block_r2[kPairBlock];
  for (long begin = 0; begin < n_pairs; begin += kPairBlock) {
    int* const block_k = touch_k + sums.gathered;
    const long n_touching = GatherTouchingPairs<kStore, kNormals>(
        begin, std::min(n_pairs, begin + kPairBlock), c, pi, pj, px, py, prad, hx, hy, ofx, ofy, ocross, ofn, omu,
        obx, oby, orel, onx, ony, block_k, block_dx, block_dy, block_r2);
    sums.gathered += n_touching;
    // Pass 2: the block's touching pairs, in list order, block after block, so each
    // disk's force is summed in the same order as a single pass over the list would:
    // every bit is the same.
    for (long q = 0; q < n_touching; ++q) {
      const long k = block_k[q];
      const int i = pi[k], j = pj[k];
      const double dx = block_dx[q], dy = block_dy[q], r2 = block_r2[q];
      const double ri = prad[i], rj = prad[j];
      const double reach = ri + rj;
      const double r = std::sqrt(r2);
      const double inv_r = 1.0 / r;
      const double nx = dx * inv_r, ny = dy * inv_r;  // unit normal from i to j
      if constexpr (kNormals) {
        onx[k] = nx;
        ony[k] = ny;
      }
      const double overlap = reach - r;
      const double fn = kn * overlap;  // contact::NormalForce
      const double mu_ij = rule(fn, pmu[i], pmu[j]);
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
  list.touch_k.resize(list.size());
  if (fp.store_normals) {
    list.normal_x.resize(list.size());
    list.normal_y.resize(list.size());
  }
  if (!fp.keep_pair_forces && fp.threads <= 1) {
    auto fused = [&](auto kernel) {
      return kernel(n, c, rule, list.pi.data(), list.pj.data(), p.x.data(), p.y.data(), p.vx.data(),
                    p.vy.data(), p.omega.data(), p.radius.data(), p.mu.data(), list.xi_x.data(),
                    list.xi_y.data(), nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr,
                    p.fx.data(), p.fy.data(), p.torque.data(), list.normal_x.data(), list.normal_y.data(),
                    list.touch_k.data());
    };
    const PairSums sums =
        fp.store_normals ? fused(PairKernel<Rule, false, true>) : fused(PairKernel<Rule, false, false>);
    list.touch_count = sums.gathered;
    return sums;
  }
  list.touch_count = -1;  // gathered per thread range below, not in one run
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
                           fp.store_normals ? list.normal_y.data() + begin : nullptr, list.touch_k.data() + begin);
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

namespace {
// The walls' share of ComputeVelocities: the top wall's speed and the velocities of
// the wall disks. Returns the free disks' drain rate (the top wall's speed over the
// gap in a drained shear, else 0).
double SetWallVelocities(SystemState& s, const MotionParams& mp) {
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
  return mp.drained ? s.v_top / gap : 0.0;
}
}  // namespace

void ComputeVelocities(SystemState& s, const MotionParams& mp) {
  Particles& p = s.p;
  const double drain = SetWallVelocities(s, mp);
  FreeDiskVelocities(s.n_free, mp.gammadot, s.y_mid(), drain, s.y_bottom, p.y.data(), p.fx.data(),
                     p.fy.data(), p.torque.data(), p.zeta.data(), p.zeta_rot.data(), p.vx.data(),
                     p.vy.data(), p.omega.data());
}

namespace {
// Disks per block of the Euler move (AdvanceEuler): what one of its passes writes
// and the next reads (the velocities, the displacements since the build, the
// non-affine speeds) is still in L1 then (a block's ~15 per-disk arrays: 30 KB),
// where three passes over whole arrays of 16 384 disks (128 KB each) stream them
// through L2 and beyond again and again.
constexpr int kDiskBlock = 256;

// The Euler move of disks, element by element, so that it vectorises
// (__restrict on parameters: GCC ignores it on locals). The two largest-value
// reductions stay out of this loop: GCC vectorises a max only under
// -ffinite-math-only, and scalar they made the whole pass scalar (perf: ~8 % of
// a step). nonaffine2[k] is |V - V^a|^2 of disk k.
void MoveDisks(int n, double lx, double inv_lx, double gd, double y_mid, double dt, double* __restrict x,
               double* __restrict y, double* __restrict th, double* __restrict ddx, double* __restrict ddy,
               const double* __restrict vx, const double* __restrict vy, const double* __restrict om,
               double* __restrict nonaffine2) {
  for (int k = 0; k < n; ++k) {
    const double ux = vx[k] - gd * (y[k] - y_mid);
    nonaffine2[k] = ux * ux + vy[k] * vy[k];
    double xn = x[k] + vx[k] * dt;
    xn -= lx * std::floor(xn * inv_lx);
    x[k] = xn;
    y[k] += vy[k] * dt;
    th[k] += om[k] * dt;
    ddx[k] += ux * dt;
    ddy[k] += vy[k] * dt;
  }
}

// max(init, v[0], ..., v[n-1]) with std::max's rule (a NaN in v is passed over, a NaN
// init stays), in four independent chains: the maximum of non-negative numbers is
// exact in any order, so this equals the one-chain loop bit for bit.
double MaxOf(const double* __restrict v, int n, double init) {
  double m0 = init, m1 = 0.0, m2 = 0.0, m3 = 0.0;
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    m0 = std::max(m0, v[k]);
    m1 = std::max(m1, v[k + 1]);
    m2 = std::max(m2, v[k + 2]);
    m3 = std::max(m3, v[k + 3]);
  }
  for (; k < n; ++k) m0 = std::max(m0, v[k]);
  return std::max(std::max(m0, m1), std::max(m2, m3));
}

// The same for |(ddx, ddy)|^2, squared on the fly: writing them to scratch for
// MaxOf instead cost 0.3-1.4 ns per particle-step at N = 948 (A/B, 2026-12-24).
double MaxOfSquares(const double* __restrict ddx, const double* __restrict ddy, int n, double init) {
  double m0 = init, m1 = 0.0, m2 = 0.0, m3 = 0.0;
  int k = 0;
  for (; k + 4 <= n; k += 4) {
    m0 = std::max(m0, ddx[k] * ddx[k] + ddy[k] * ddy[k]);
    m1 = std::max(m1, ddx[k + 1] * ddx[k + 1] + ddy[k + 1] * ddy[k + 1]);
    m2 = std::max(m2, ddx[k + 2] * ddx[k + 2] + ddy[k + 2] * ddy[k + 2]);
    m3 = std::max(m3, ddx[k + 3] * ddx[k + 3] + ddy[k + 3] * ddy[k + 3]);
  }
  for (; k < n; ++k) m0 = std::max(m0, ddx[k] * ddx[k] + ddy[k] * ddy[k]);
  return std::max(std::max(m0, m1), std::max(m2, m3));
}
}  // namespace

double AdvanceEuler(SystemState& s, const MotionParams& mp, double dt) {
  // ComputeVelocities, then move, wrap, track the non-affine displacement since the
  // last list build and the largest non-affine speed of a free disk: in blocks of
  // kDiskBlock disks, each block's velocities, move and maxima before the next.
  // A disk's velocity reads only its own state, so the arithmetic is that of
  // ComputeVelocities followed by one move over all disks, and the maxima are exact
  // in any order: the same bits.
  Particles& p = s.p;
  const double drain = SetWallVelocities(s, mp);
  const double lx = s.lx, inv_lx = 1.0 / s.lx, y_mid = s.y_mid();
  double nonaffine2[kDiskBlock];  // of the block's disks
  double max_nonaffine2 = 0.0, max_displacement2 = s.max_build_displacement2;
  const auto move = [&](int begin, int end) {
    MoveDisks(end - begin, lx, inv_lx, mp.gammadot, y_mid, dt, p.x.data() + begin, p.y.data() + begin,
              p.theta.data() + begin, p.dx_build.data() + begin, p.dy_build.data() + begin, p.vx.data() + begin,
              p.vy.data() + begin, p.omega.data() + begin, nonaffine2);
    max_displacement2 =
        MaxOfSquares(p.dx_build.data() + begin, p.dy_build.data() + begin, end - begin, max_displacement2);
  };
  for (int begin = 0; begin < s.n_free; begin += kDiskBlock) {
    const int end = std::min(s.n_free, begin + kDiskBlock);
    FreeDiskVelocities(end - begin, mp.gammadot, y_mid, drain, s.y_bottom, p.y.data() + begin, p.fx.data() + begin,
                       p.fy.data() + begin, p.torque.data() + begin, p.zeta.data() + begin,
                       p.zeta_rot.data() + begin, p.vx.data() + begin, p.vy.data() + begin, p.omega.data() + begin);
    move(begin, end);
    max_nonaffine2 = MaxOf(nonaffine2, end - begin, max_nonaffine2);
  }
  // The wall disks move with their walls (their speeds set above).
  for (int begin = s.n_free; begin < s.total(); begin += kDiskBlock) move(begin, std::min(s.total(), begin + kDiskBlock));
  s.max_build_displacement2 = max_displacement2;
  s.build_strain += mp.gammadot * dt;
  s.y_top += s.v_top * dt;
  return std::sqrt(max_nonaffine2) * dt;
}

}  // namespace dst
