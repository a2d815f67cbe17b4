// Small value types shared by every fit: an estimate with its standard error,
// the solver's report, robust-loss choice, and their JSON forms.
#pragma once

#include <ceres/ceres.h>
#include <nlohmann/json.hpp>

#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace dst::fitter {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A fitted quantity. err is one standard error; NaN when unknown.
struct Estimate {
  double value = kNaN;
  double err = kNaN;
};

// Third tier of Ceres errors: what the solver said, kept in FIT.json.
struct SolverReport {
  std::string termination = "NOT_RUN";  // ceres::TerminationTypeToString
  std::string message;                  // summary.message
  int iterations = 0;                   // successful + unsuccessful steps
  double final_cost = kNaN;             // 0.5 * sum of squared (normalised) residuals
  int points = 0;
  int parameters = 0;
  bool weighted = false;      // residuals divided by data errors
  double reduced_chi2 = kNaN; // 2 * final_cost / (points - parameters)
  double error_scale = 1.0;   // the standard errors were multiplied by this (see CovarianceScale)
};

enum class Loss { kNone, kHuber, kCauchy };
Loss ParseLoss(const std::string& name);  // throws std::invalid_argument
std::string LossName(Loss loss);
// A new ceres loss (owned by the problem) or nullptr for plain least squares.
// `scale` is in units of the normalised residual (one data error).
ceres::LossFunction* MakeLoss(Loss loss, double scale);

// Solver options shared by all the fits: small dense problems, quiet.
ceres::Solver::Options SmallProblemOptions();
SolverReport MakeReport(const ceres::Solver::Summary& summary, int points, int parameters,
                         bool weighted);
bool Converged(const SolverReport& report);

// The factor by which a fit multiplies Ceres' covariance (which assumes
// unit-variance residuals), stored as report.error_scale = sqrt(factor):
// - without data errors, the residual variance 2F/(N - p);
// - with data errors, max(1, reduced chi^2) (the Birge ratio, as the PDG scales
//   inconsistent measurements): when the points scatter about the model more
//   than their errors allow, the errors are understated or the model misses,
//   and either way the parameters are known no better than that scatter says.
//   A chi^2 below 1 never shrinks the errors. Unscaled error = err / error_scale.
double CovarianceScale(SolverReport& report);

// Covariance of one parameter block of size n, or false if Ceres reports it
// rank-deficient. Ceres assumes unit-variance residuals; the caller scales.
bool BlockCovariance(ceres::Problem& problem, double* block, int n, std::vector<double>& cov);

nlohmann::json ToJson(const Estimate& e);
nlohmann::json ToJson(const SolverReport& r);

}  // namespace dst::fitter
