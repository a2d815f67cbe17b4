#include "dst/engine/config.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "dst/engine/contact_law.hpp"
#include "dst/engine/summary.hpp"

namespace dst {

// The keyword is the registration table's (contact_law.hpp).
const char* ToString(FrictionModel m) { return contact::FrictionKeyword(m); }

const char* ToString(ControlMode m) {
  switch (m) {
    case ControlMode::kPressure: return "pressure";
    case ControlMode::kVolume: return "volume";
  }
  return "?";
}

const char* ToString(Integrator i) {
  switch (i) {
    case Integrator::kEuler: return "euler";
    case Integrator::kAdaptive: return "adaptive";
    case Integrator::kRkc: return "rkc";
  }
  return "?";
}

const char* ToString(Termination t) {
  switch (t) {
    case Termination::kCompleted: return "completed";
    case Termination::kTargetErrorReached: return "target_error_reached";
    case Termination::kInterrupted: return "interrupted";
    case Termination::kBlowUp: return "blow_up";
    case Termination::kNoMeasurement: return "no_measurement";
  }
  return "?";
}

namespace {

// Records the first violated constraint as "key: value: constraint".
struct Checker {
  std::string* why;
  bool ok = true;
  void require(bool cond, const char* key, double value, const char* constraint) {
    if (ok && !cond) {
      ok = false;
      if (why) *why = fmt::format("{}: {}: {}", key, value, constraint);
    }
  }
  void require(bool cond, const char* key, double value, const std::string& constraint) {
    require(cond, key, value, constraint.c_str());
  }
  void finite(const char* key, double v) { require(std::isfinite(v), key, v, "must be finite"); }
};

// The largest height the free disks can ever occupy between the wall disks, in d:
// every disk at its largest diameter (1 + p), packed no looser than the imposed
// area fraction (volume control) or than lift-off (pressure control, a blow-up
// below kLiftoffAreaFraction). A band of excluded layers at least half of it can
// never hold a measurement.
double LargestAccessibleHeight(const RunConfig& c) {
  const double largest_d = 1.0 + c.system.polydispersity;
  const double largest_free_area = c.system.n * M_PI * 0.25 * largest_d * largest_d;
  const double loosest_phi = c.control.mode == ControlMode::kVolume ? c.control.phi : kLiftoffAreaFraction;
  return largest_free_area / (c.system.lx * loosest_phi);
}

// Strain sheared when run.max_time ends the run (infinite without a limit).
double MaxTimeStrain(const RunConfig& c) {
  if (c.run.max_time <= 0) return std::numeric_limits<double>::infinity();
  const double gammadot = c.control.mode == ControlMode::kPressure ? c.control.J : c.control.rate;
  return c.run.max_time * gammadot;
}

}  // namespace

bool RunConfig::IsValid(std::string* why) const {
  Checker c{why};
  // Every real-valued key, named once beside its value: each must be finite.
  const std::pair<const char*, double> real_keys[] = {
      {"system.lx", system.lx},
      {"system.polydispersity", system.polydispersity},
      {"system.excluded_layers", system.excluded_layers},
      {"contact.kn", contact.kn},
      {"contact.kt_over_kn", contact.kt_over_kn},
      {"friction.mu", friction.mu},
      {"friction.fcl", friction.fcl},
      {"friction.frictional_fraction", friction.frictional_fraction},
      {"control.J", control.J},
      {"control.phi", control.phi},
      {"control.rate", control.rate},
      {"run.strain", run.strain},
      {"run.transient", run.transient},
      {"run.settle_strain", run.settle_strain},
      {"run.settle_time", run.settle_time},
      {"run.undrained_settle_time", run.undrained_settle_time},
      {"run.dt_factor", run.dt_factor},
      {"run.max_displacement", run.max_displacement},
      {"run.sample_every", run.sample_every},
      {"run.checkpoint_every", run.checkpoint_every},
      {"run.target_rel_error", run.target_rel_error},
      {"run.target_phi_error", run.target_phi_error},
      {"run.min_measure_time", run.min_measure_time},
      {"run.max_time", run.max_time},
      {"run.max_overlap", run.max_overlap},
      {"output.snapshot_every", output.snapshot_every},
  };
  for (const auto& [key, value] : real_keys) c.finite(key, value);
  c.require(system.n >= 2, "system.n", system.n, "must be at least 2");
  c.require(system.n <= 10'000'000, "system.n", system.n, "must be at most 1e7");
  c.require(system.polydispersity >= 0 && system.polydispersity < 1, "system.polydispersity",
            system.polydispersity, "must be in [0, 1)");
  c.require(system.lx >= 4, "system.lx", system.lx, "must be at least 4 diameters");
  c.require(system.excluded_layers >= 0, "system.excluded_layers", system.excluded_layers,
            "must be >= 0");
  c.require(contact.kn > 0, "contact.kn", contact.kn, "must be > 0");
  c.require(contact.kt_over_kn >= 0 && contact.kt_over_kn <= 1, "contact.kt_over_kn",
            contact.kt_over_kn, "must be in [0, 1]");
  c.require(friction.mu >= 0, "friction.mu", friction.mu, "must be >= 0");
  c.require(friction.fcl >= 0, "friction.fcl", friction.fcl, "must be >= 0");
  c.require(friction.frictional_fraction >= 0 && friction.frictional_fraction <= 1,
            "friction.frictional_fraction", friction.frictional_fraction, "must be in [0, 1]");
  if (control.mode == ControlMode::kPressure) {
    c.require(control.J > 0, "control.J", control.J, "must be > 0");
    c.require(control.J <= 10, "control.J", control.J, "must be <= 10 (walls lift off)");
  } else {
    c.require(control.phi > 0 && control.phi < 0.95, "control.phi", control.phi,
              "must be in (0, 0.95)");
    c.require(control.rate > 0, "control.rate", control.rate, "must be > 0");
    // f_cl is the force unit under volume control (DeriveUnits), so friction.fcl is
    // never read there: a value other than the default would be silently ignored.
    const double default_fcl = FrictionConfig{}.fcl;
    c.require(friction.fcl == default_fcl, "friction.fcl", friction.fcl,
              fmt::format("is not read under control.mode volume, where f_cl is the force unit (control.rate = "
                          "gammadot eta0 d/f_cl, contact.kn in f_cl/d); remove it (default {})",
                          default_fcl));
  }
  c.require(run.strain > 0, "run.strain", run.strain, "must be > 0");
  c.require(run.settle_strain >= 0, "run.settle_strain", run.settle_strain, "must be >= 0");
  c.require(run.settle_time >= 0, "run.settle_time", run.settle_time, "must be >= 0");
  c.require(run.undrained_settle_time >= 0, "run.undrained_settle_time", run.undrained_settle_time,
            "must be >= 0");
  c.require(run.transient < run.strain, "run.transient", run.transient,
            "must be smaller than run.strain");
  // Euler on one contact between the two smallest disks is stable only for
  // dt k_n (1/zeta_i + 1/zeta_j) < 2, i.e. dt_factor < 1: beyond it every scheme here fails.
  c.require(run.dt_factor > 0 && run.dt_factor <= 1, "run.dt_factor", run.dt_factor,
            "must be in (0, 1] (the single-contact stability bound)");
  c.require(run.max_displacement > 0, "run.max_displacement", run.max_displacement, "must be > 0");
  c.require(run.sample_every > 0 && run.sample_every <= run.strain, "run.sample_every",
            run.sample_every, "must be in (0, run.strain]");
  c.require(run.target_rel_error >= 0, "run.target_rel_error", run.target_rel_error,
            "must be >= 0");
  c.require(run.target_phi_error > 0, "run.target_phi_error", run.target_phi_error, "must be > 0");
  c.require(run.min_measure_time >= 0, "run.min_measure_time", run.min_measure_time, "must be >= 0");
  c.require(run.max_time >= 0, "run.max_time", run.max_time, "must be >= 0 (0: no limit)");
  c.require(run.target_rel_error == 0 || run.max_time == 0 || run.max_time > run.min_measure_time,
            "run.max_time", run.max_time,
            "must exceed run.min_measure_time when run.target_rel_error is set (or be 0: no limit)");
  // Runs that could only end in no_measurement (Termination): decided here, before
  // anything is computed, where the configuration alone decides it.
  if (c.ok) {
    const double height = LargestAccessibleHeight(*this);
    c.require(2.0 * system.excluded_layers < height, "system.excluded_layers", system.excluded_layers,
              fmt::format("leaves no band to measure: twice it must be below the largest gap the {} disks "
                          "can fill, {:.4g} d (system.n, system.lx, system.polydispersity{}); lower "
                          "system.excluded_layers",
                          system.n, height,
                          control.mode == ControlMode::kVolume ? ", control.phi" : ", at lift-off"));
    const double max_time_strain = MaxTimeStrain(*this);
    c.require(run.transient < max_time_strain, "run.max_time", run.max_time,
              fmt::format("ends the run at strain {:.4g} ({} = {}), not past run.transient = {}: no sample "
                          "would be averaged; raise run.max_time above {:.4g} or lower run.transient",
                          max_time_strain, control.mode == ControlMode::kPressure ? "control.J" : "control.rate",
                          control.mode == ControlMode::kPressure ? control.J : control.rate, run.transient,
                          run.transient / (max_time_strain / run.max_time)));
  }
  c.require(run.max_overlap > 0 && run.max_overlap < 1, "run.max_overlap", run.max_overlap,
            "must be in (0, 1)");
  c.require(run.rkc_stages >= 2 && run.rkc_stages <= 256, "run.rkc_stages", run.rkc_stages,
            "must be in [2, 256]");
  c.require(std::isfinite(run.rkc_damping) && run.rkc_damping >= 0 && run.rkc_damping <= 100, "run.rkc_damping",
            run.rkc_damping, "must be in [0, 100]");
  c.require(run.threads >= 1 && run.threads <= 256, "run.threads", run.threads,
            "must be in [1, 256]");
  c.require(output.velocity_bins >= 1, "output.velocity_bins", output.velocity_bins,
            "must be >= 1");
  return c.ok;
}

}  // namespace dst
