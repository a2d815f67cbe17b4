// Synthetic tables drawn from known parameters, for recovery tests and the
// worked example in docs/fitting.md.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "dst/fitter/binary_fit.hpp"
#include "dst/fitter/chi_model.hpp"
#include "dst/fitter/clm_fit.hpp"
#include "dst/fitter/combination.hpp"

namespace dst::fitter {

struct BinaryTruth {
  CombinationLaw phic{0.78, 0.84, 2.0};
  CombinationLaw k{1.0, 0.5, 0.4};
  CombinationLaw m{2.0, 1.5, 2.2};
};

struct SyntheticBinaryOptions {
  std::vector<double> chi{0.0, 0.2, 0.4, 0.6, 0.8, 1.0};
  int points_per_group = 20;
  double phi_min = 0.6;        // loosest packing of each group
  double closest_gap = 0.005;  // phic - phi of the densest point
  double noise = 0.03;         // relative (log-normal) noise on eta
  bool with_errors = true;     // write eta_err = noise * eta (and phi_err = phi_noise when > 0)
  double phi_noise = 0.0;      // absolute error of the measured phi (errors in variables)
};

// Each group's gaps phic - phi are log-spaced, as they are when J is
// log-spaced and phi = phic + k' J^0.45 (paper Eq. phi).
std::vector<GroupData> SynthesizeBinary(const BinaryTruth& truth, const SyntheticBinaryOptions& options,
                                         std::mt19937_64& rng);
// CSV with columns group,chi_f,phi,eta[,eta_err].
std::string BinaryTableCsv(const std::vector<GroupData>& groups, bool with_errors);

// A CLM series: chi_f from Eq. (chi_f) with the smooth laws, phi from Eq. (phi)
// and eta from Eq. (eta-chi) with the binary truth.
struct ClmTruth {
  BinaryTruth binary;
  // k1 = 1/(1+(x/0.3)^1.5), k2 = 1 + 0.1 ln x, k3 = exp(ln(1e-3) + 0.5 ln x).
  ChiModel chi{-1.2039728043259361, 1.5, 1.0, 0.1, -6.907755278982137, 0.5};
  CombinationLaw kprime{-0.6, -0.4, 1.0};
  double phi_exponent = 0.45;
};

struct SyntheticClmOptions {
  std::vector<double> fcl{0.03, 0.1, 0.3, 1.0, 3.0};
  double J_min = 1e-4, J_max = 1e-1;
  int points_per_group = 12;
  double chi_noise = 0.005;  // absolute
  double phi_noise = 5e-4;   // absolute
  double eta_noise = 0.03;   // relative
};

std::vector<ClmRow> SynthesizeClm(const ClmTruth& truth, const SyntheticClmOptions& options, std::mt19937_64& rng);
// CSV with columns fcl,J,chi_f,phi,eta.
std::string ClmTableCsv(const std::vector<ClmRow>& rows);

}  // namespace dst::fitter
