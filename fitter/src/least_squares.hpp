// One small nonlinear least-squares problem with one parameter block of N,
// solved by Ceres, with standard errors. Used by the CLM fits (chi_f and phi),
// whose models are functors `template <T> T operator()(const T* p, const Sample&)`.
//
// Residuals are (y - model) / err. Without data errors (err NaN) every residual
// is divided by 1. The covariance is scaled by CovarianceScale (estimate.hpp),
// because ceres::Covariance assumes unit-variance residuals.
#pragma once

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "dst/fitter/estimate.hpp"

namespace dst::fitter {

template <int N>
struct SmallFit {
  std::array<double, N> p{};
  std::vector<double> covariance;  // N x N row-major, scaled; empty if unavailable
  bool covariance_ok = false;
  SolverReport solver;
  double err(int i) const { return covariance_ok ? std::sqrt(covariance[i * N + i]) : kNaN; }
  // The first failed check, or empty: too few points, no convergence, rank deficiency.
  std::string problem() const {
    if (solver.points < solver.parameters + 1)
      return fmt::format("{} points, fewer than parameters+1 = {}", solver.points, solver.parameters + 1);
    if (!Converged(solver)) return fmt::format("solver did not converge: {} ({})", solver.termination, solver.message);
    if (!covariance_ok) return "covariance rank-deficient";
    return {};
  }
};

template <typename Model, typename Sample>
struct ModelResidual {
  const Model* model;
  Sample sample;
  double y, sigma;
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    const T value = (*model)(p, sample);
    if (!(value == value)) return false;  // NaN: outside the model's domain
    residual[0] = (T(y) - value) / sigma;
    return true;
  }
};

template <int N, typename Model, typename Sample>
SmallFit<N> LeastSquares(const Model& model, const std::vector<Sample>& samples,
                          const std::vector<double>& y, const std::vector<double>& err,
                          const std::array<double, N>& seed, const std::vector<int>& constant = {},
                          Loss loss = Loss::kNone, double loss_scale = 1.0) {
  SmallFit<N> fit;
  fit.p = seed;
  const int free_parameters = N - static_cast<int>(constant.size());
  const int n = static_cast<int>(samples.size());
  fit.solver.points = n;
  fit.solver.parameters = free_parameters;
  if (n < free_parameters + 1) return fit;
  bool weighted = true;
  for (double e : err) weighted = weighted && e > 0 && std::isfinite(e);
  ceres::Problem problem;
  for (int i = 0; i < n; ++i) {
    using Residual = ModelResidual<Model, Sample>;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Residual, 1, N>(
                                 new Residual{&model, samples[i], y[i], weighted ? err[i] : 1.0}),
                             MakeLoss(loss, loss_scale), fit.p.data());
  }
  if (!constant.empty()) problem.SetManifold(fit.p.data(), new ceres::SubsetManifold(N, constant));
  ceres::Solver::Summary summary;
  ceres::Solve(SmallProblemOptions(), &problem, &summary);
  fit.solver = MakeReport(summary, n, free_parameters, weighted);
  if (!Converged(fit.solver)) return fit;
  std::vector<double> cov;
  if (!BlockCovariance(problem, fit.p.data(), N, cov)) return fit;
  const double scale = CovarianceScale(fit.solver);
  for (double& c : cov) c *= scale;
  fit.covariance = cov;
  fit.covariance_ok = true;
  return fit;
}

}  // namespace dst::fitter
