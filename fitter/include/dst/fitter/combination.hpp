// Combination form, paper Eq. (phic):  y(chi) = y_f g(chi) + y_nf (1 - g(chi)),
// g(chi) = chi^b, used for phic, k and m (and k' of the CLM phi fit).
// chi is the measured fraction of frictional contacts chi_f; y_f and y_nf are
// the fully frictional (chi = 1) and frictionless (chi = 0) limits.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "dst/fitter/estimate.hpp"

namespace dst::fitter {

// The three numbers of one combination law, as plain values.
struct CombinationLaw {
  double frictional = kNaN;    // y_f
  double frictionless = kNaN;  // y_nf
  double b = kNaN;             // exponent of g(chi) = chi^b, b > 0
  double operator()(double chi) const;
};

// g(chi) = chi^b with g(0) = 0 exactly (b > 0), templated for autodiff.
template <typename T>
T CombinationWeight(double chi, const T& b) {
  if (chi <= 0) return T(0.0);
  if (chi >= 1) return T(1.0);
  using std::exp;
  return exp(b * std::log(chi));
}

struct CombinationPoint {
  double chi = kNaN;
  double y = kNaN;
  double err = kNaN;  // one standard error of y; NaN -> unweighted fit
};

struct CombinationFit {
  std::string quantity;  // "phic", "k", "m", ...
  Estimate frictional, frictionless, b;
  std::vector<double> covariance;  // of (y_f, y_nf, b), row-major
  bool determined = false;
  std::string reason;
  SolverReport solver;
  // 95 % profile-likelihood interval of b: where the weighted chi^2 minimised over
  // (y_f, y_nf) at fixed b rises by at most 3.84 (chi^2 with one degree of freedom)
  // times the covariance scale (the Birge ratio squared, as for b.err). NaN where
  // the profile stays below the threshold out to b = 1e-3 or 1e3 (the side is
  // unbounded); both NaN when not computed (a robust loss, or undetermined).
  // b's likelihood is far from Gaussian when b is weakly determined, so this, not
  // b +- 1.96 err, is the interval compared with the paper (docs/fitting.md).
  double b_profile_low = kNaN, b_profile_high = kNaN;
  bool b_profile_computed = false;
  // The spread of b over the justified variants of the same fit (docs/fitting.md):
  // the fit without weights and each fit leaving one group out (jackknife). The
  // systematic error is the largest |b_variant - b| of those that are determined;
  // NaN when none is. The J-range variant is another table (fits/binary_low_J.json).
  double b_unweighted = kNaN;
  std::vector<double> b_leave_one_out;  // NaN where that fit is not determined
  double b_systematic = kNaN;
  CombinationLaw law() const { return {frictional.value, frictionless.value, b.value}; }
};

// The weighted chi^2 of the law at fixed b, minimised over (y_f, y_nf): linear
// least squares. Weights 1/err^2 (or 1 / sigma^2 for unweighted points).
double CombinationProfileChi2(const std::vector<CombinationPoint>& points, const std::vector<double>& weights,
                                double b);

// Weighted fit of y(chi); needs at least 4 points (parameters + 1).
// b is fitted as b = exp(beta) so that it stays positive without a bound.
CombinationFit FitCombination(const std::string& quantity,
                               const std::vector<CombinationPoint>& points, Loss loss,
                               double loss_scale);

// FitCombination plus CombinationFit's systematic variants (unweighted, leave
// one group out): the two-stage fit the paper comparison uses.
CombinationFit FitCombinationWithSystematics(const std::string& quantity,
                                                const std::vector<CombinationPoint>& points);

nlohmann::json ToJson(const CombinationFit& fit);

}  // namespace dst::fitter
