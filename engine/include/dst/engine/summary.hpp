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
};

const char* ToString(Termination t);

struct Estimate {
  double value = 0.0;
  double err = 0.0;  // standard error of the mean (block averaging)
};

struct RunSummary {
  Estimate phi;       // central-band area fraction
  Estimate eta;       // sigma_xy / (eta0 gammadot), in eta0
  Estimate mu;        // sigma_xy / sigma_yy
  Estimate chi_f;     // frictional contacts / all contacts, central band
  Estimate z;         // contacts per particle, central band
  Estimate pressure;  // sigma_yy in units of P (pressure mode) or f_cl/d (volume mode)
  Estimate sigma_xy;  // shear stress in the same units
  double J = 0.0;        // eta0 gammadot / P (pressure mode: the input; volume: measured)
  double fcl_pd = 0.0;   // f_cl / (P d) (pressure mode: input; volume: from measured P)
  double rate = 0.0;     // gammadot eta0 d / f_cl (volume: input; pressure: J / fcl)
  double gammadot = 0.0; // internal units
  double velocity_slope = 0.0;  // fitted d v_x / d y in the central band / gammadot
  double mean_overlap = 0.0;    // time-averaged, in d
  double max_overlap = 0.0;     // largest seen during averaging, in d
  double strain = 0.0;            // strain sheared (after compaction)
  double transient_strain = 0.0;  // strain discarded before averaging
  bool transient_detected = false;
  long samples = 0;               // samples averaged
  long steps = 0;
  double wall_seconds = 0.0;
  double dt = 0.0;
  Termination termination = Termination::kCompleted;
  std::string message;  // human-readable reason, e.g. the blow-up cause and fix
};

}  // namespace dst
