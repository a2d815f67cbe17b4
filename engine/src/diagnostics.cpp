#include "diagnostics.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace dst {

double TransientOverlapBound(const RunSettings& run) {
  return std::max(run.max_overlap, std::min(kTransientOverlapFactor * run.max_overlap, kTransientOverlapCap));
}

std::string FaultSite::Where(const LoopCounters& shear) const {
  return shearing ? fmt::format("at step {}, strain {:.6g}", shear.step, shear.strain)
                  : fmt::format("at step {} of this phase (strain {:.6g} into it)", phase_steps, phase_strain);
}

std::string FaultSite::BoundName(double bound) const {
  return shearing ? fmt::format("run.max_overlap = {}", bound)
                  : fmt::format("{} (the bound before shearing, {:g} x run.max_overlap up to {:g})", bound,
                                kTransientOverlapFactor, kTransientOverlapCap);
}

double FaultSite::OverlapBound(const RunSettings& run) const {
  return shearing ? run.max_overlap : TransientOverlapBound(run);
}

std::string OverlapFaultMessage(const OverlapFault& f, const RunConfig& cfg, const Units& units,
                                const FaultSite& site, const LoopCounters& counters) {
  // Viscous collisions press disks with ~ zeta gammadot d: a stiffness small
  // against that is the cause, not the time step.
  const double viscous_stiffness = units.kn / (TranslationalDrag(1.0) * units.gammadot);
  if (viscous_stiffness < 100.0) {
    return fmt::format(
        "overlap {:.3g} of the pair diameter between disks {} and {} exceeds {} "
        "{}: the shear rate is too high for this stiffness "
        "(k_n/(zeta gammadot d) = {:.3g} < 100): lower control.J or raise contact.kn (now {})",
        f.overlap, f.worst_i, f.worst_j, site.BoundName(f.bound), site.Where(counters), viscous_stiffness,
        cfg.contact.kn);
  }
  // A time step past the stability limit makes the overlaps oscillate and grow by
  // a large factor a step; a load the springs cannot carry raises them smoothly
  // (the worst overlap changing by under 1 % a step).
  const double change = std::abs(f.overlap - f.previous_overlap);
  if (f.previous_overlap > 0.0 && change < 0.01 * f.overlap) {
    return fmt::format(
        "overlap {:.3g} of the pair diameter between disks {} and {} exceeds {} "
        "{}: it rose smoothly ({:.3g} a step before), so the time step is not the cause: the disks "
        "are too soft for the load (raise contact.kn, now {}) or run.max_overlap (now {}) is too tight for it",
        f.overlap, f.worst_i, f.worst_j, site.BoundName(f.bound), site.Where(counters), f.previous_overlap,
        cfg.contact.kn, cfg.run.max_overlap);
  }
  return fmt::format(
      "overlap {:.3g} of the pair diameter between disks {} and {} exceeds {} "
      "{}: the time step is too large for this stiffness (lower "
      "run.dt_factor, now {}) or the disks are too soft for the load (raise contact.kn, now {})",
      f.overlap, f.worst_i, f.worst_j, site.BoundName(f.bound), site.Where(counters), cfg.run.dt_factor,
      cfg.contact.kn);
}

std::string ParticleFault(const SystemState& s, double liftoff_gap, const RunConfig& cfg, const FaultSite& site,
                          const LoopCounters& counters) {
  if (!std::isfinite(s.y_top) || !std::isfinite(s.v_top))
    return fmt::format("the top wall position became {} {}: lower run.dt_factor", s.y_top, site.Where(counters));
  // Disks are named by their creation label, the column of the run file's snapshots.
  const auto label = [&](int k) { return s.p.id.empty() ? k : s.p.id[static_cast<std::size_t>(k)]; };
  for (int k = 0; k < s.n_free; ++k) {
    const double y = s.p.y[k];
    if (!std::isfinite(s.p.x[k]) || !std::isfinite(y))
      return fmt::format("disk {} has a non-finite position {}: lower run.dt_factor", label(k), site.Where(counters));
    if (y < s.y_bottom - s.wall_radius_bottom || y > s.y_top + s.wall_radius_top) {
      return fmt::format(
          "disk {} escaped through the {} wall {}: the disks are too soft "
          "for the load (raise contact.kn, now {}) or the time step too large (run.dt_factor {})",
          label(k), y < s.y_bottom ? "bottom" : "top", site.Where(counters), cfg.contact.kn, cfg.run.dt_factor);
    }
  }
  if (s.gap() > liftoff_gap) {
    return fmt::format(
        "the top wall lifted off (gap {:.4g} d, global area fraction {:.3f} < 0.15) {}: J = {} is too large for a "
        "confined dense suspension; lower control.J",
        s.gap(), s.global_phi(), site.Where(counters), cfg.control.J);
  }
  return "";
}

}  // namespace dst
