// The outcome of one run (Ceres-style Summary): steady-state means with errors,
// cost, and why the run stopped. Written to /summary in run.h5 and to summary.json.
#pragma once

#include <string>

namespace dst {

enum class Termination {
  kCompleted,           // reached run.strain
  kTargetErrorReached,  // run.target_rel_error met before run.strain
  kInterrupted,         // SIGINT/SIGTERM: a final checkpoint was written
  kBlowUp,              // numerical fault: NaN, overlap beyond bound, wall escape
  // Reached run.strain or run.max_time without measuring: no sample after the
  // transient (or too few for an error bar), or a central band that was empty.
  // Its estimates are NaN and it never counts as done; the message names the
  // limit and the key to change.
  kNoMeasurement,
};

// The fewest samples after the transient that make a measurement: block
// averaging gives no error bar from fewer (BlockAverage, statistics.cpp).
inline constexpr long kMinMeasuredSamples = 4;

const char* ToString(Termination t);

struct Estimate {
  double value = 0.0;
  double err = 0.0;  // standard error of the mean (block averaging)
  // The blocking estimate reached a plateau with enough blocks behind it. When
  // false, the series is short against its correlation time and err is a lower
  // bound (docs/physics.md, "Measurement").
  bool converged = true;
};

struct RunSummary {
  Estimate phi;       // central-band area fraction
  Estimate eta;       // sigma_xy / (eta0 gammadot), in eta0
  Estimate mu;        // sigma_xy / sigma_yy
  Estimate chi_f;     // frictional contacts / all contacts, central band
  Estimate chi_f_force;  // normal force on frictional contacts / on all contacts, central band
  Estimate z;         // contacts per particle, central band
  Estimate pressure;  // sigma_yy in units of P (pressure mode) or f_cl/d (volume mode)
  Estimate sigma_xy;  // shear stress in the same units
  double J = 0.0;        // eta0 gammadot / P (pressure mode: the input; volume: measured)
  double fcl_pd = 0.0;   // f_cl / (P d): friction.fcl in pressure mode, critical_load / P in volume mode
                         // (the record key stays for the committed records: ARCHITECTURE.md, "Names")
  double rate = 0.0;     // gammadot eta0 d / f_cl (volume: input; pressure: J / friction.fcl)
  double gammadot = 0.0; // internal units
  double velocity_slope = 0.0;  // fitted d v_x / d y in the central band / gammadot
  double mean_overlap = 0.0;    // time-averaged, in d
  double max_overlap = 0.0;     // largest seen during averaging, in d
  double strain = 0.0;            // strain sheared (after compaction)
  double transient_strain = 0.0;  // strain discarded before averaging
  double measured_time = 0.0;     // time averaged over, in eta0/P (pressure) or the volume unit
  double phi_drift_z = 0.0;       // HalvesDriftZ of the averaged phi and eta series
  double eta_drift_z = 0.0;
  bool transient_detected = false;
  long samples = 0;               // samples averaged
  long steps = 0;
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;  // process CPU time (user + system, all threads), over all sessions
  double dt = 0.0;
  Termination termination = Termination::kCompleted;
  std::string message;  // human-readable reason, e.g. the blow-up cause and fix
  // This session went on from RunOptions::continue_from at this strain (< 0: it did
  // not). Not in run.h5: the run's bits are a straight run's, only the way differs.
  double continued_from_strain = -1.0;
};

// One table of the summary's fields, so that /summary in run.h5 (written and
// read) and summary.json can never disagree. The integer, flag and text fields
// (steps, samples, transient_detected, termination, message) are written by name.
// Each estimate writes name, name + "_err" and name + "_err_converged".
struct SummaryEstimateField {
  const char* name;  // the value; name + "_err" its standard error
  Estimate RunSummary::*member;
};
inline constexpr SummaryEstimateField kSummaryEstimates[] = {
    {"phi", &RunSummary::phi},           {"eta", &RunSummary::eta},
    {"mu", &RunSummary::mu},             {"chi_f", &RunSummary::chi_f},
    {"chi_f_force", &RunSummary::chi_f_force},  // NaN when read from a file older than the field
    {"z", &RunSummary::z},               {"pressure", &RunSummary::pressure},
    {"sigma_xy", &RunSummary::sigma_xy},
};
struct SummaryScalarField {
  const char* name;
  double RunSummary::*member;
};
inline constexpr SummaryScalarField kSummaryScalars[] = {
    {"J", &RunSummary::J},
    {"fcl_pd", &RunSummary::fcl_pd},
    {"rate", &RunSummary::rate},  // infinite when f_cl = 0 (null in JSON)
    {"gammadot", &RunSummary::gammadot},
    {"velocity_slope", &RunSummary::velocity_slope},
    {"mean_overlap", &RunSummary::mean_overlap},
    {"max_overlap", &RunSummary::max_overlap},
    {"strain", &RunSummary::strain},
    {"transient_strain", &RunSummary::transient_strain},
    {"measured_time", &RunSummary::measured_time},
    {"phi_drift_z", &RunSummary::phi_drift_z},  // NaN when read from a file older than the field
    {"eta_drift_z", &RunSummary::eta_drift_z},
    {"wall_seconds", &RunSummary::wall_seconds},
    {"cpu_seconds", &RunSummary::cpu_seconds},  // NaN when read from a file older than the field
    {"dt", &RunSummary::dt},
};

}  // namespace dst
