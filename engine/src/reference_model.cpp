#include "reference_model.hpp"

#include <cmath>

#include "dst/engine/contact_law.hpp"

namespace dst {

namespace {

double PairMu(const ForceParams& fp, double fn, double mu_i, double mu_j) {
  return contact::WithFrictionRule(fp.model, fp.mu, fp.critical_load, [&](auto rule) { return rule(fn, mu_i, mu_j); });
}

}  // namespace

void ReferenceModel::ComputeForces(SystemState& s) {
  Particles& p = s.p;
  const int n = s.total();
  for (int k = 0; k < n; ++k) p.fx[k] = p.fy[k] = p.torque[k] = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (p.kind[i] != ParticleKind::kFree && p.kind[j] != ParticleKind::kFree) continue;
      const double dx = s.wrap_dx(p.x[j] - p.x[i]);
      const double dy = p.y[j] - p.y[i];
      const double dist = std::sqrt(dx * dx + dy * dy);
      const double overlap = p.radius[i] + p.radius[j] - dist;
      const auto key = std::make_pair(i, j);
      if (overlap <= 0.0) {
        history_.erase(key);
        continue;
      }
      const double nx = dx / dist, ny = dy / dist;
      const double fn = contact::NormalForce(fp_.kn, overlap);
      const double mu_ij = PairMu(fp_, fn, p.mu[i], p.mu[j]);
      // contact point velocities: v + omega x r, r = +r_i n from i, -r_j n from j
      const double vcix = p.vx[i] - p.omega[i] * p.radius[i] * ny;
      const double vciy = p.vy[i] + p.omega[i] * p.radius[i] * nx;
      const double vcjx = p.vx[j] + p.omega[j] * p.radius[j] * ny;
      const double vcjy = p.vy[j] - p.omega[j] * p.radius[j] * nx;
      const double vrx = vcix - vcjx, vry = vciy - vcjy;
      const double vn = vrx * nx + vry * ny;
      TangentialHistory& h = history_[key];
      const contact::TangentialResult t = contact::TangentialSpring(
          h.x, h.y, nx, ny, vrx - vn * nx, vry - vn * ny, fp_.dt, fp_.kt, mu_ij, fn);
      const double fx = -fn * nx + t.ftx, fy = -fn * ny + t.fty;
      p.fx[i] += fx;
      p.fy[i] += fy;
      p.fx[j] -= fx;
      p.fy[j] -= fy;
      const double cross = nx * t.fty - ny * t.ftx;
      p.torque[i] += p.radius[i] * cross;
      p.torque[j] += p.radius[j] * cross;
    }
  }
}

}  // namespace dst
