// Per-group divergence fit, paper Eq. (eta-phi):  eta/eta0 = k (phic - phi)^(-m),
// fitted in log form  log eta = log k - m log(phic - phi).
//
// phic is kept strictly above the largest phi of the group by the
// reparametrisation phic = max(phi) + exp(u): log of a negative gap would be NaN
// (REFERENCE.md, Ceres pitfalls), and a bound constraint would leave a parameter
// sitting on its bound with no meaningful error.
#pragma once

#include <string>
#include <vector>

#include "dst/fitter/estimate.hpp"

namespace dst::fitter {

struct DivergencePoint {
  double phi = kNaN;
  double eta = kNaN;
  double eta_err = kNaN;  // absolute error of eta; NaN when the table has none
  double phi_err = kNaN;  // standard error of phi; NaN when the table has none
  // Where the point came from ("table.csv:7 (run 2b6382bf15bec060)"), so a group
  // that cannot be fitted names its worst row; empty for points made in code.
  std::string where;
};

struct DivergenceOptions {
  Loss loss = Loss::kNone;
  double loss_scale = 1.0;  // in units of one residual error (see divergence_fit.cpp)
  // phic - max(phi) below this is "on the bound": the data do not locate phic.
  double min_gap = 1e-6;
  // phic above this is unphysical for disks (and means the data are too far
  // from the divergence to locate it).
  double max_phic = 1.0;
  // The distance to divergence, phic - max(phi), must be known to this relative
  // precision; otherwise phic, k and m are degenerate and reported undetermined.
  // 0.25: with 0.5, data whose closest point sits 0.1-0.24 below phic were
  // occasionally "determined" with errors several times too small. Compared
  // with the error before the Birge ratio (SolverReport::error_scale).
  double max_relative_gap_error = 0.25;
  // Propagate phi_err into each point's weight (effective variance): near phic an
  // error in phi moves log eta by m/(phic - phi) times as much, so
  //   sigma_eff^2 = sigma_log_eta^2 + (m / (phic - phi))^2 sigma_phi^2,
  // refitted until the weights are those of the solution (a damped fixed point,
  // see SolveDivergence; at most max_weight_solves solves, else the group is not
  // determined). Only with eta_err (weighted fits).
  bool use_phi_errors = true;
  // 60: the committed binary groups settle in 6-10.
  int max_weight_solves = 60;
};
// m and u = log(phic - max phi) of a solution within this (relative, or absolute
// below 1) of the point its weights were evaluated at: the weights have settled.
inline constexpr double kEffectiveVarianceTolerance = 1e-6;

struct GroupFit {
  std::string label;       // value of the group column
  double chi = kNaN;       // mean measured chi_f of the group
  double chi_err = kNaN;   // standard error of that mean (not propagated)
  int points = 0;
  double max_phi = kNaN;
  Estimate phic, k, m, log_k;
  // Covariance of (phic, log k, m), row-major, after scaling.
  std::vector<double> covariance;
  bool determined = false;
  std::string reason;      // why not determined; empty when determined
  double residual_rms_log_eta = kNaN;  // RMS of log eta residuals at the optimum
  SolverReport solver;
  bool phi_errors_used = false;  // effective variance (DivergenceOptions::use_phi_errors)
  int solves = 0;                // nonlinear solves (more than 1 with phi errors)
  // The phi-error weights are those of the reported solution (always true
  // without phi errors); a group whose weights do not settle is not determined.
  bool effective_variance_settled = false;
};

// sigma of log eta of one point with its phi error propagated through Eq. eta-phi.
double EffectiveSigmaLogEta(double sigma_log_eta, double phi_err, double m, double gap);

GroupFit FitDivergence(const std::string& label, double chi, double chi_err,
                        const std::vector<DivergencePoint>& points,
                        const DivergenceOptions& options);

// log eta predicted by the fit, for tests and plots.
double DivergenceLogEta(double phi, double phic, double log_k, double m);

nlohmann::json ToJson(const GroupFit& g);

}  // namespace dst::fitter
