// Prediction along curves of the (J, f_cl/Pd) plane (paper Eqs. eta-J and D):
//   chi_f = chi_f(x, J)                      (Eq. chi_f with the smooth laws)
//   phi   = phic(chi_f) + k'(chi_f) J^e      (Eq. phi)
//   eta   = k(chi_f) (phic(chi_f) - phi)^(-m(chi_f))   (Eq. eta-chi)
// with x = f_cl/(P d) set by the protocol:
//   const_fcl_pd : x = fcl                   (P fixed at fixed f_cl; gamma-dot varies)
//   const_fcl_gd : x = fcl_gd J              (gamma-dot fixed; P = gamma-dot eta0 / J)
//   d_family     : x = D (J/J0)^(-alpha)     (Eq. D: D = x (J/J0)^alpha)
// D = 0 gives x = 0 (chi_f = 1, frictional), D = inf gives x = inf (chi_f = 0).
//
// "P rises": at fixed f_cl (the particle property), P d / f_cl = 1/x, so along
// any curve log P = -log x + const. Negative dynamic compressibility is
// d phi / d log P < 0, i.e. d phi / d log x > 0. When x is constant along the
// curve (const_fcl_pd, alpha = 0, D = 0 or inf) P does not change and the
// compressibility along the curve is not defined ("not_applicable").
#pragma once

#include <string>
#include <vector>

#include "dst/fitter/chi_model.hpp"
#include "dst/fitter/combination.hpp"

namespace dst::fitter {

struct PredictionModel {
  CombinationLaw phic, k, m;   // binary fit (Eq. phic, eta-chi)
  CombinationLaw phi_phic;     // phic(chi) used in Eq. phi (the same as phic when copied from the binary fit)
  CombinationLaw kprime;       // k'(chi) of Eq. phi
  double phi_exponent = 0.45;
  ChiModel chi;
};

// Reads a FIT.json produced by `dst fit clm --binary`. Throws
// std::invalid_argument "FIT.json: key 'phi_model.kprime_f': missing" etc.
PredictionModel load_prediction_model(const nlohmann::json& fit, const std::string& path);

enum class Protocol { const_fcl_pd, const_fcl_gd, d_family };
Protocol parse_protocol(const std::string& name);  // throws std::invalid_argument
std::string protocol_name(Protocol p);
std::string protocol_parameter_name(Protocol p);    // fcl_pd, fcl_gd, alpha

struct CurveSpec {
  Protocol protocol = Protocol::d_family;
  double parameter = 0;  // fcl (const_fcl_pd), fcl_gd (const_fcl_gd) or alpha (d_family)
  double D = 1, J0 = 1e-3;
};

// f_cl/(P d) at J for a curve; 0 and inf are allowed (the two limits).
double fcl_pd(const CurveSpec& spec, double J);

struct CurvePoint {
  double J = 0, fcl = 0, chi_f = 0, phi = 0, eta = 0;
  double pressure = 0;  // P d / f_cl = 1/x (inf at x = 0)
  bool valid = true;    // phi < phic(chi_f): inside the divergence law
  int branch = 0;       // increments where d eta / d phi changes sign
  int negative_compressibility = 0;  // 1 on segments with d phi / d log P < 0, -1 if not applicable
};

struct Cusp {
  double J, phi, eta;
  std::string kind;  // "phi_turning" (two viscosities at one phi) or "eta_turning"
};
struct Range {
  double J_lo, J_hi, phi_lo, phi_hi, pressure_lo, pressure_hi;
};

struct Curve {
  CurveSpec spec;
  std::vector<CurvePoint> points;
  std::vector<Cusp> cusps;
  bool compressibility_applicable = true;
  std::vector<Range> negative_compressibility;
  int invalid_points = 0;
};

std::vector<double> log_spaced(double lo, double hi, int n);
Curve predict_curve(const PredictionModel& model, const CurveSpec& spec, const std::vector<double>& J);

// CSV with columns <param>,J,fcl,chi_f,phi,eta,pressure,branch,negative_compressibility,valid.
std::string curves_csv(const std::vector<Curve>& curves);
nlohmann::json curves_json(const std::vector<Curve>& curves);

}  // namespace dst::fitter
