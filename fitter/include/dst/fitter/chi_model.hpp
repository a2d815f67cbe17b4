// chi_f(f_cl/Pd, J), paper Eq. (chi_f):
//   chi_f = k1 + (1 - k1) J^k2 / (k3 + J^k2),
// with k1, k2, k3 functions of x = f_cl/(P d). The paper leaves those functions
// open; dst uses the simplest smooth forms that respect the limits:
//   k1(x) = 1 / (1 + (x / x1)^p1)   chi_f as J -> 0 (quasi-static limit) must go
//                                   from 1 (f_cl -> 0: every contact frictional) to
//                                   0 (f_cl -> inf: none), a logistic in ln x;
//   k2(x) = a2 + c2 ln x            the steepness of the J crossover, linear in ln x;
//   k3(x) = exp(a3 + c3 ln x)       positive (a pole otherwise), a power law in x, so
//                                   the crossover J* = k3^(1/k2) moves as a power of x.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "dst/fitter/estimate.hpp"

namespace dst::fitter {

// The three numbers of Eq. (chi_f) at one x.
struct ChiShape {
  double k1 = kNaN, k2 = kNaN, k3 = kNaN;
  double operator()(double J) const {
    const double h = std::pow(J, k2);
    return k1 + (1 - k1) * h / (k3 + h);
  }
};

template <typename T>
T ChiShapeAt(const T& k1, const T& k2, const T& k3, double J) {
  using std::exp;
  const T h = exp(k2 * std::log(J));
  return k1 + (T(1.0) - k1) * h / (k3 + h);
}

// The six numbers of the smooth laws above.
struct ChiModel {
  double ln_x1 = kNaN, p1 = kNaN, a2 = kNaN, c2 = kNaN, a3 = kNaN, c3 = kNaN;
  ChiShape Shape(double x) const;
  // chi_f at x = f_cl/Pd and J, with the exact limits chi_f(0, J) = 1 and
  // chi_f(inf, J) = 0 (D = 0 and D = inf curves of the paper's Fig. 3).
  double operator()(double x, double J) const;
};

template <typename T>
T ChiModelAt(const T* p, double x, double J) {
  using std::exp;
  const double lx = std::log(x);
  const T k1 = T(1.0) / (T(1.0) + exp(p[1] * (T(lx) - p[0])));
  const T k2 = p[2] + p[3] * lx;
  const T k3 = exp(p[4] + p[5] * lx);
  return ChiShapeAt(k1, k2, k3, J);
}

}  // namespace dst::fitter
