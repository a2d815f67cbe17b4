#include "dst/fitter/chi_model.hpp"

namespace dst::fitter {

ChiShape ChiModel::Shape(double x) const {
  const double lx = std::log(x);
  return {1.0 / (1.0 + std::exp(p1 * (lx - ln_x1))), a2 + c2 * lx, std::exp(a3 + c3 * lx)};
}

double ChiModel::operator()(double x, double J) const {
  if (x <= 0) return 1.0;           // f_cl = 0: the CLM is fully frictional
  if (std::isinf(x)) return 0.0;    // f_cl = inf: fully frictionless
  const double p[6] = {ln_x1, p1, a2, c2, a3, c3};
  return ChiModelAt(p, x, J);
}

}  // namespace dst::fitter
