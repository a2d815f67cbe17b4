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

// Every real-valued key is finite (each named once, beside its value).
void RequireFinite(const RunConfig& r, Checker& c) {
  const std::pair<const char*, double> real_keys[] = {
      {"system.lx", r.system.lx},
      {"system.polydispersity", r.system.polydispersity},
      {"system.excluded_layers", r.system.excluded_layers},
      {"contact.kn", r.contact.kn},
      {"contact.kt_over_kn", r.contact.kt_over_kn},
      {"friction.mu", r.friction.mu},
      {"friction.fcl", r.friction.fcl},
      {"friction.frictional_fraction", r.friction.frictional_fraction},
      {"control.J", r.control.J},
      {"control.phi", r.control.phi},
      {"control.rate", r.control.rate},
      {"run.strain", r.run.strain},
      {"run.transient", r.run.transient},
      {"run.settle_strain", r.run.settle_strain},
      {"run.settle_time", r.run.settle_time},
      {"run.undrained_settle_time", r.run.undrained_settle_time},
      {"run.dt_factor", r.run.dt_factor},
      {"run.max_displacement", r.run.max_displacement},
      {"run.sample_every", r.run.sample_every},
      {"run.checkpoint_every", r.run.checkpoint_every},
      {"run.target_rel_error", r.run.target_rel_error},
      {"run.target_phi_error", r.run.target_phi_error},
      {"run.min_measure_time", r.run.min_measure_time},
      {"run.max_time", r.run.max_time},
      {"run.max_overlap", r.run.max_overlap},
      {"output.snapshot_every", r.output.snapshot_every},
  };
  for (const auto& [key, value] : real_keys) c.finite(key, value);
}

// The ranges of system.*, contact.* and friction.*.
void RequireSystemContactFriction(const RunConfig& r, Checker& c) {
  c.require(r.system.n >= 2, "system.n", r.system.n, "must be at least 2");
  c.require(r.system.n <= 10'000'000, "system.n", r.system.n, "must be at most 1e7");
  c.require(r.system.polydispersity >= 0 && r.system.polydispersity < 1, "system.polydispersity",
            r.system.polydispersity, "must be in [0, 1)");
  c.require(r.system.lx >= 4, "system.lx", r.system.lx, "must be at least 4 diameters");
  c.require(r.system.excluded_layers >= 0, "system.excluded_layers", r.system.excluded_layers,
            "must be >= 0");
  c.require(r.contact.kn > 0, "contact.kn", r.contact.kn, "must be > 0");
  c.require(r.contact.kt_over_kn >= 0 && r.contact.kt_over_kn <= 1, "contact.kt_over_kn",
            r.contact.kt_over_kn, "must be in [0, 1]");
  c.require(r.friction.mu >= 0, "friction.mu", r.friction.mu, "must be >= 0");
  c.require(r.friction.fcl >= 0, "friction.fcl", r.friction.fcl, "must be >= 0");
  c.require(r.friction.frictional_fraction >= 0 && r.friction.frictional_fraction <= 1,
            "friction.frictional_fraction", r.friction.frictional_fraction, "must be in [0, 1]");
}

// The keys of the control mode in use.
void RequireControl(const RunConfig& r, Checker& c) {
  if (r.control.mode == ControlMode::kPressure) {
    c.require(r.control.J > 0, "control.J", r.control.J, "must be > 0");
    c.require(r.control.J <= 10, "control.J", r.control.J, "must be <= 10 (walls lift off)");
  } else {
    c.require(r.control.phi > 0 && r.control.phi < 0.95, "control.phi", r.control.phi,
              "must be in (0, 0.95)");
    c.require(r.control.rate > 0, "control.rate", r.control.rate, "must be > 0");
    // f_cl is the force unit under volume control (DeriveUnits), so friction.fcl is
    // never read there: a value other than the default would be silently ignored.
    const double default_fcl = FrictionConfig{}.fcl;
    c.require(r.friction.fcl == default_fcl, "friction.fcl", r.friction.fcl,
              fmt::format("is not read under control.mode volume, where f_cl is the force unit (control.rate = "
                          "gammadot eta0 d/f_cl, contact.kn in f_cl/d); remove it (default {})",
                          default_fcl));
  }
}

// The ranges of the run's lengths, steps and stop rule.
void RequireRunRanges(const RunConfig& r, Checker& c) {
  c.require(r.run.strain > 0, "run.strain", r.run.strain, "must be > 0");
  c.require(r.run.settle_strain >= 0, "run.settle_strain", r.run.settle_strain, "must be >= 0");
  c.require(r.run.settle_time >= 0, "run.settle_time", r.run.settle_time, "must be >= 0");
  c.require(r.run.undrained_settle_time >= 0, "run.undrained_settle_time", r.run.undrained_settle_time,
            "must be >= 0");
  c.require(r.run.transient < r.run.strain, "run.transient", r.run.transient,
            "must be smaller than run.strain");
  // Euler on one contact between the two smallest disks is stable only for
  // dt k_n (1/zeta_i + 1/zeta_j) < 2, i.e. dt_factor < 1: beyond it every scheme here fails.
  c.require(r.run.dt_factor > 0 && r.run.dt_factor <= 1, "run.dt_factor", r.run.dt_factor,
            "must be in (0, 1] (the single-contact stability bound)");
  c.require(r.run.max_displacement > 0, "run.max_displacement", r.run.max_displacement, "must be > 0");
  c.require(r.run.sample_every > 0 && r.run.sample_every <= r.run.strain, "run.sample_every",
            r.run.sample_every, "must be in (0, run.strain]");
  c.require(r.run.target_rel_error >= 0, "run.target_rel_error", r.run.target_rel_error,
            "must be >= 0");
  c.require(r.run.target_phi_error > 0, "run.target_phi_error", r.run.target_phi_error, "must be > 0");
  c.require(r.run.min_measure_time >= 0, "run.min_measure_time", r.run.min_measure_time, "must be >= 0");
  c.require(r.run.max_time >= 0, "run.max_time", r.run.max_time, "must be >= 0 (0: no limit)");
  c.require(r.run.target_rel_error == 0 || r.run.max_time == 0 || r.run.max_time > r.run.min_measure_time,
            "run.max_time", r.run.max_time,
            "must exceed run.min_measure_time when run.target_rel_error is set (or be 0: no limit)");
}

// Runs that cannot measure anything.
void RequireMeasurable(const RunConfig& r, Checker& c) {
  // Runs that could only end in no_measurement (Termination): decided here, before
  // anything is computed, where the configuration alone decides it.
  if (c.ok) {
    const double height = LargestAccessibleHeight(r);
    c.require(2.0 * r.system.excluded_layers < height, "system.excluded_layers", r.system.excluded_layers,
              fmt::format("leaves no band to measure: twice it must be below the largest gap the {} disks "
                          "can fill, {:.4g} d (system.n, system.lx, system.polydispersity{}); lower "
                          "system.excluded_layers",
                          r.system.n, height,
                          r.control.mode == ControlMode::kVolume ? ", control.phi" : ", at lift-off"));
    const double max_time_strain = MaxTimeStrain(r);
    c.require(r.run.transient < max_time_strain, "run.max_time", r.run.max_time,
              fmt::format("ends the run at strain {:.4g} ({} = {}), not past run.transient = {}: no sample "
                          "would be averaged; raise run.max_time above {:.4g} or lower run.transient",
                          max_time_strain, r.control.mode == ControlMode::kPressure ? "control.J" : "control.rate",
                          r.control.mode == ControlMode::kPressure ? r.control.J : r.control.rate, r.run.transient,
                          r.run.transient / (max_time_strain / r.run.max_time)));
  }
}

// The overlap bound, the rkc stepper, threads and output.
void RequireSteppingAndOutput(const RunConfig& r, Checker& c) {
  c.require(r.run.max_overlap > 0 && r.run.max_overlap < 1, "run.max_overlap", r.run.max_overlap,
            "must be in (0, 1)");
  c.require(r.run.rkc_stages >= 2 && r.run.rkc_stages <= 256, "run.rkc_stages", r.run.rkc_stages,
            "must be in [2, 256]");
  c.require(std::isfinite(r.run.rkc_damping) && r.run.rkc_damping >= 0 && r.run.rkc_damping <= 100, "run.rkc_damping",
            r.run.rkc_damping, "must be in [0, 100]");
  c.require(r.run.threads >= 1 && r.run.threads <= 256, "run.threads", r.run.threads,
            "must be in [1, 256]");
  c.require(r.output.velocity_bins >= 1, "output.velocity_bins", r.output.velocity_bins,
            "must be >= 1");
}

}  // namespace

// Each part checks in turn; the first violated constraint is the one reported.
bool RunConfig::IsValid(std::string* why) const {
  Checker c{why};
  RequireFinite(*this, c);
  RequireSystemContactFriction(*this, c);
  RequireControl(*this, c);
  RequireRunRanges(*this, c);
  RequireMeasurable(*this, c);
  RequireSteppingAndOutput(*this, c);
  return c.ok;
}

}  // namespace dst
