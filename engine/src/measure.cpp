#include "measure.hpp"

#include <algorithm>
#include <cmath>

namespace dst {

Band CentralBand(const SystemState& s, double excluded_layers) {
  return {s.y_bottom + s.wall_radius_bottom + excluded_layers,
          s.y_top - s.wall_radius_top - excluded_layers};
}

double DiskAreaBelow(double r, double h) {
  if (h <= -r) return 0.0;
  if (h >= r) return M_PI * r * r;
  return r * r * std::acos(-h / r) + h * std::sqrt(r * r - h * h);
}

double SegmentFractionInside(double y0, double dy, const Band& band) {
  const double lo = std::min(y0, y0 + dy), hi = std::max(y0, y0 + dy);
  if (hi - lo <= 0.0) return (y0 >= band.y_lo && y0 <= band.y_hi) ? 1.0 : 0.0;
  const double inside = std::min(hi, band.y_hi) - std::max(lo, band.y_lo);
  return inside > 0.0 ? inside / (hi - lo) : 0.0;
}

BandSample MeasureBand(const SystemState& s, const NeighborList& list, double kn,
                       double excluded_layers) {
  BandSample out;
  const Band band = CentralBand(s, excluded_layers);
  out.gap = s.gap();
  const Particles& p = s.p;
  if (band.height() <= 0.0) return out;
  const double area = s.lx * band.height();

  double disk_area = 0.0;
  double sy = 0, sv = 0, syy = 0, syv = 0;
  for (int k = 0; k < s.n_free; ++k) {
    const double r = p.radius[k];
    disk_area += DiskAreaBelow(r, band.y_hi - p.y[k]) - DiskAreaBelow(r, band.y_lo - p.y[k]);
    if (p.y[k] >= band.y_lo && p.y[k] <= band.y_hi) {
      ++out.disks;
      sy += p.y[k];
      sv += p.vx[k];
      syy += p.y[k] * p.y[k];
      syv += p.y[k] * p.vx[k];
    }
  }
  out.phi = disk_area / area;
  if (out.disks > 1) {
    const double n = static_cast<double>(out.disks);
    const double var = syy / n - (sy / n) * (sy / n);
    if (var > 0) out.velocity_slope = (syv / n - (sy / n) * (sv / n)) / var;
  }

  // Contact virial, tension positive: sigma_ab = (1/A) sum_c w_c b_a F_b with b the
  // branch vector i -> j and F the force on i; each contact is weighted by the
  // fraction w_c of its branch inside the band. Compression positive is -sigma_yy.
  double sxx = 0, sxy = 0, syx = 0, syy_c = 0;
  long touching_in_band = 0, frictional_in_band = 0, sliding_in_band = 0;
  long contact_ends_in_band = 0;
  double fn_in_band = 0.0, frictional_fn_in_band = 0.0;
  double sum_overlap = 0.0;
  long touching = 0;
  const PairForces& f = list.forces;
  for (std::size_t c = 0; c < list.size(); ++c) {
    if (f.fn[c] <= 0.0) continue;
    const int i = list.pi[c], j = list.pj[c];
    const double overlap = f.fn[c] / kn;
    sum_overlap += overlap;
    out.max_overlap = std::max(out.max_overlap, overlap);
    ++touching;
    const double w = SegmentFractionInside(p.y[i], f.by[c], band);
    if (w > 0.0) {
      sxx += w * f.bx[c] * f.fx[c];
      sxy += w * f.bx[c] * f.fy[c];
      syx += w * f.by[c] * f.fx[c];
      syy_c += w * f.by[c] * f.fy[c];
    }
    // Contact point: on the branch, at distance r_i from i's centre.
    const double t = p.radius[i] / (p.radius[i] + p.radius[j]);
    const double yc = p.y[i] + t * f.by[c];
    if (yc >= band.y_lo && yc <= band.y_hi) {
      ++touching_in_band;
      fn_in_band += f.fn[c];
      if (f.mu[c] > 0.0) {
        ++frictional_in_band;
        frictional_fn_in_band += f.fn[c];
        const double ft = std::hypot(f.fx[c] + f.fn[c] * f.bx[c] / std::hypot(f.bx[c], f.by[c]),
                                     f.fy[c] + f.fn[c] * f.by[c] / std::hypot(f.bx[c], f.by[c]));
        if (ft >= f.mu[c] * f.fn[c] * (1.0 - 1e-9)) ++sliding_in_band;
      }
    }
    if (p.kind[i] == ParticleKind::kFree && p.y[i] >= band.y_lo && p.y[i] <= band.y_hi)
      ++contact_ends_in_band;
    if (p.kind[j] == ParticleKind::kFree && p.y[j] >= band.y_lo && p.y[j] <= band.y_hi)
      ++contact_ends_in_band;
  }
  out.sigma_xx = -sxx / area;
  out.sigma_yy = -syy_c / area;
  // Symmetric part of the tension-positive tensor; with the top wall moving +x the
  // resisting shear stress is positive.
  out.sigma_xy = 0.5 * (sxy + syx) / area;
  out.contacts = touching_in_band;
  out.chi_f = touching_in_band > 0 ? static_cast<double>(frictional_in_band) / touching_in_band : 0.0;
  out.chi_f_force = fn_in_band > 0.0 ? frictional_fn_in_band / fn_in_band : 0.0;
  out.sliding = frictional_in_band > 0 ? static_cast<double>(sliding_in_band) / frictional_in_band : 0.0;
  out.z = out.disks > 0 ? static_cast<double>(contact_ends_in_band) / out.disks : 0.0;
  out.mean_overlap = touching > 0 ? sum_overlap / touching : 0.0;

  double wall_fx = 0.0, wall_fy = 0.0;
  for (int k = s.first_top(); k < s.total(); ++k) {
    wall_fx += p.fx[k];
    wall_fy += p.fy[k];
  }
  out.wall_shear = -wall_fx / s.lx;  // the disks drag the top wall backwards
  out.wall_normal = wall_fy / s.lx;
  return out;
}

std::vector<int> FrictionalContactCounts(const SystemState& s, const NeighborList& list) {
  std::vector<int> count(s.total(), 0);
  for (std::size_t c = 0; c < list.size(); ++c) {
    if (list.forces.fn[c] > 0.0 && list.forces.mu[c] > 0.0) {
      ++count[list.pi[c]];
      ++count[list.pj[c]];
    }
  }
  return count;
}

void AccumulateVelocityProfile(const SystemState& s, std::vector<double>& sum,
                               std::vector<double>& count) {
  const int bins = static_cast<int>(sum.size());
  for (int k = 0; k < s.n_free; ++k) {
    const double rel = (s.p.y[k] - s.y_bottom) / s.gap();
    const int b = std::clamp(static_cast<int>(rel * bins), 0, bins - 1);
    sum[b] += s.p.vx[k];
    count[b] += 1.0;
  }
}

}  // namespace dst
