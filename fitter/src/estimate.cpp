#include "dst/fitter/estimate.hpp"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dst::fitter {

Loss ParseLoss(const std::string& name) {
  if (name == "none" || name.empty()) return Loss::kNone;
  if (name == "huber") return Loss::kHuber;
  if (name == "cauchy") return Loss::kCauchy;
  throw std::invalid_argument("loss: '" + name + "' is not one of none, huber, cauchy");
}

std::string LossName(Loss loss) {
  switch (loss) {
    case Loss::kNone: return "none";
    case Loss::kHuber: return "huber";
    case Loss::kCauchy: return "cauchy";
  }
  return "none";
}

ceres::LossFunction* MakeLoss(Loss loss, double scale) {
  switch (loss) {
    case Loss::kNone: return nullptr;
    case Loss::kHuber: return new ceres::HuberLoss(scale);
    case Loss::kCauchy: return new ceres::CauchyLoss(scale);
  }
  return nullptr;
}

ceres::Solver::Options SmallProblemOptions() {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 500;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.num_threads = 1;
  return options;
}

SolverReport MakeReport(const ceres::Solver::Summary& summary, int points, int parameters,
                         bool weighted) {
  SolverReport r;
  r.termination = ceres::TerminationTypeToString(summary.termination_type);
  r.message = summary.message;
  r.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  r.final_cost = summary.final_cost;
  r.points = points;
  r.parameters = parameters;
  r.weighted = weighted;
  if (points > parameters) r.reduced_chi2 = 2.0 * summary.final_cost / (points - parameters);
  return r;
}

bool Converged(const SolverReport& report) { return report.termination == "CONVERGENCE"; }

double CovarianceScale(SolverReport& report) {
  double scale = report.reduced_chi2;
  if (report.weighted) scale = std::isfinite(report.reduced_chi2) ? std::max(1.0, report.reduced_chi2) : 1.0;
  report.error_scale = std::sqrt(scale);
  return scale;
}

bool BlockCovariance(ceres::Problem& problem, double* block, int n, std::vector<double>& cov) {
  // A rank-deficient covariance is an expected outcome here, reported as
  // "not determined"; silence glog's ERROR line about it.
  FLAGS_minloglevel = google::GLOG_FATAL;
  ceres::Covariance::Options options;
  // Dense SVD detects rank deficiency through the reciprocal condition number
  // instead of failing deep inside a sparse factorisation.
  options.algorithm_type = ceres::DENSE_SVD;
  options.null_space_rank = 0;
  options.min_reciprocal_condition_number = 1e-14;
  options.num_threads = 1;
  ceres::Covariance covariance(options);
  std::vector<std::pair<const double*, const double*>> blocks{{block, block}};
  if (!covariance.Compute(blocks, &problem)) return false;
  cov.assign(static_cast<std::size_t>(n * n), 0.0);
  if (!covariance.GetCovarianceBlock(block, block, cov.data())) return false;
  for (double c : cov)
    if (!std::isfinite(c)) return false;
  for (int i = 0; i < n; ++i)
    if (!(cov[static_cast<std::size_t>(i * n + i)] >= 0)) return false;
  return true;
}

static nlohmann::json NumberOrNull(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

nlohmann::json ToJson(const Estimate& e) {
  return {{"value", NumberOrNull(e.value)}, {"err", NumberOrNull(e.err)}};
}

nlohmann::json ToJson(const SolverReport& r) {
  return {{"termination", r.termination}, {"message", r.message},
          {"iterations", r.iterations},   {"final_cost", NumberOrNull(r.final_cost)},
          {"points", r.points},           {"parameters", r.parameters},
          {"weighted", r.weighted},       {"reduced_chi2", NumberOrNull(r.reduced_chi2)},
          {"error_scale", NumberOrNull(r.error_scale)}};
}

}  // namespace dst::fitter
