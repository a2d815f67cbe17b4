// The validated configuration of one run. The engine knows no YAML: the loader
// in sweep/ maps a run file onto this struct and calls IsValid() before any run.
#pragma once

#include <cstdint>
#include <string>

namespace dst {

// Bumped whenever a change alters the numbers a run produces (physics, stepping,
// measurement). Part of every run id, so the sweep cache re-runs stale results.
// 4: the measured shear under pressure control is undrained (the paper's drag
//    relative to gammadot y x only), after a drained then an undrained settle;
//    mu = <sigma_xy>/<sigma_yy>; the transient is also detected on the pressure.
inline constexpr int kPhysicsVersion = 4;

// Below this global area fraction the top wall has lifted off (a blow-up): the
// gap can never grow past free area / (lx x this), which bounds the band a run
// can measure in before it starts (RunConfig::IsValid).
inline constexpr double kLiftoffAreaFraction = 0.15;

enum class FrictionModel {
  kFrictionless,  // mu_ij = 0 for every contact
  kConstant,      // mu_ij = mu for every contact
  kCriticalLoad,  // CLM: mu_ij = mu while f_n > f_cl, else 0 (paper Eq. 1)
  kBinary,        // mu_ij = sqrt(mu_i mu_j), a fraction N_f of disks has mu_i = mu
  kCriticalLoadShifted,  // LF_DEM's CLM: |f_t| <= mu (f_n - f_cl) while f_n > f_cl, else 0
};

// The two readings of the Critical Load Model: friction.fcl is their force scale.
inline bool HasCriticalLoad(FrictionModel m) {
  return m == FrictionModel::kCriticalLoad || m == FrictionModel::kCriticalLoadShifted;
}

enum class ControlMode {
  kPressure,  // top wall carries a constant load P Lx; P = 1 internally
  kVolume,    // walls at a fixed gap set by phi; f_cl = 1 internally
};

enum class Integrator {
  kEuler,     // explicit overdamped Euler, fixed dt
  kAdaptive,  // Euler with dt bounded by the stability limit and a max displacement
  kRkc,       // first-order damped Runge-Kutta-Chebyshev, run.rkc_stages stages (rkc.hpp)
};

// Every value of the two enums above, for the loader's keyword lookup through
// ToString (friction rules have their table, kFrictionRules in contact_law.hpp).
inline constexpr ControlMode kControlModes[] = {ControlMode::kPressure, ControlMode::kVolume};
inline constexpr Integrator kIntegrators[] = {Integrator::kEuler, Integrator::kAdaptive, Integrator::kRkc};

struct SystemConfig {
  int n = 948;                  // free disks
  double lx = 47.0;             // periodic length in mean diameters
  double polydispersity = 0.5;  // diameters uniform in [1-p, 1+p]
  std::uint64_t seed = 1;
  double excluded_layers = 5.0;  // measurement band excludes this many d next to each wall

  bool operator==(const SystemConfig&) const = default;
};

struct ContactConfig {
  // pressure mode: k_n / P; volume mode: k_n in units of f_cl / d
  double kn = 2000.0;
  double kt_over_kn = 0.5;

  bool operator==(const ContactConfig&) const = default;
};

struct FrictionConfig {
  FrictionModel model = FrictionModel::kCriticalLoad;
  double mu = 1.0;
  // pressure mode: f_cl / (P d). Volume mode: f_cl is the force unit (= 1), so this
  // is not read; IsValid refuses any value but the default.
  double fcl = 0.1;
  double frictional_fraction = 0.5;  // binary: N_f

  bool operator==(const FrictionConfig&) const = default;
};

struct ControlConfig {
  ControlMode mode = ControlMode::kPressure;
  double J = 1e-3;    // pressure mode: eta0 gammadot / P
  double phi = 0.76;  // volume mode: area fraction between the walls
  double rate = 1e-2; // volume mode: gammadot eta0 d / f_cl
  // The measured shear is always the paper's model: drag relative to
  // V^a = gammadot y x, nothing else, so a moving wall squeezes the disks through
  // the fluid. (Until physics version 4 the fluid also dilated with the gap,
  // "drained"; that moved CLM chi_f by a third at J = 1e-3, docs/physics.md.)

  bool operator==(const ControlConfig&) const = default;
};

struct RunSettings {
  double strain = 20.0;      // total sheared strain after compaction (the maximum when
                             // target_rel_error is set; see also max_time)
  double transient = -1.0;   // strain discarded before averaging; < 0: detect it
  // Pressure control: strain sheared, drained, before the measured run starts, so
  // the gap dilates from the compacted to the sheared density unobserved.
  double settle_strain = 1.0;
  // ... and for at least this long in eta0/P: the top wall moves at its drag-limited
  // speed, so the gap reaches its sheared value after ~1000 eta0/P whatever J
  // (docs/physics.md, "Settling"). Settling lasts max(settle_strain, settle_time J).
  double settle_time = 1500.0;
  // Pressure control: then this long (eta0/P) sheared undrained, the measured
  // model, so no state made under the drained fluid reaches the measurement: the
  // gap's autocorrelation time undrained is 40-160 eta0/P at J = 0.1-1e-3 for
  // 400 disks, and grows as N (docs/physics.md, "Settling").
  double undrained_settle_time = 2000.0;
  // dt = dt_factor * (beta/2) * min zeta_i / k_n, a fraction of the integrator's
  // stability bound (Euler: beta = 2; limit ~0.48 for Euler: docs/physics.md).
  double dt_factor = 0.4;
  Integrator integrator = Integrator::kEuler;
  // rkc: stages s and damping eps (w0 = 1 + eps/s^2); beta(16, 2) ~ 0.97 s^2, so dt
  // is ~124 Euler steps for 16 force evaluations. Accuracy: results/accuracy_rkc/.
  int rkc_stages = 16;
  double rkc_damping = 2.0;
  double max_displacement = 2e-3;  // adaptive: max non-affine displacement per step (d)
  double sample_every = 0.01;      // strain between observable samples
  double checkpoint_every = 1.0;   // strain between checkpoints (<= 0: none), at least 1 % of the run
  // > 0: stop once the standard error of eta is below this fraction of eta, that of
  // phi below target_phi_error, both blocking estimates have converged and at least
  // min_measure_time has been averaged (docs/physics.md, "Measurement").
  double target_rel_error = 0.0;
  double target_phi_error = 1e-3;  // absolute standard error of phi for the target stop
  // phi follows the gap, whose fluctuations are correlated over 100-400 eta0/P at
  // J = 0.01-0.1 (results/error_bars/): a shorter average cannot know its own error.
  double min_measure_time = 2000.0;
  double max_time = 0.0;  // > 0: also stop after this long sheared (eta0/P), whatever the strain
  double max_overlap = 0.1;        // blow-up bound on overlap / mean pair diameter (shear phase;
                                   // TransientOverlapBound before it)
  int threads = 1;                 // OpenMP threads inside the run

  bool operator==(const RunSettings&) const = default;
};

struct OutputConfig {
  double snapshot_every = 5.0;  // strain between particle snapshots (<= 0: last only)
  int velocity_bins = 20;       // bins across the gap for the v_x(y) profile

  bool operator==(const OutputConfig&) const = default;
};

struct InitialConfig {
  std::string from;  // path of an earlier run.h5 to start from; empty: fresh packing

  bool operator==(const InitialConfig&) const = default;
};

struct RunConfig {
  SystemConfig system;
  ContactConfig contact;
  FrictionConfig friction;
  ControlConfig control;
  RunSettings run;
  OutputConfig output;
  InitialConfig initial;

  // Ceres-style validation of the whole struct: returns false and fills *why with
  // "key: value: constraint" for the first violated constraint.
  bool IsValid(std::string* why) const;
  // Field by field, doubles exactly (a run's identity is its exact values).
  bool operator==(const RunConfig&) const = default;
};

const char* ToString(FrictionModel m);
const char* ToString(ControlMode m);
const char* ToString(Integrator i);

}  // namespace dst
