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
// "P rises". f_cl is a particle property, so it is held fixed; then
// P d / f_cl = 1/x and log P = -log x + const along any curve. Two statements:
//  * along the curve: phi falls while P rises, d phi / d log P < 0 with P = 1/x.
//    Not defined where x is constant along the curve (const_fcl_pd, alpha = 0,
//    D = 0 or inf): P does not change there ("not_applicable"). Along a
//    d_family curve gamma-dot changes too (P ~ gamma-dot^(alpha/(1+alpha))), so
//    this mixes compression with shear-rate dilation.
//  * the dynamic compressibility of the paper: d phi / d log P at fixed
//    gamma-dot (and f_cl). Raising P by d log P at fixed gamma-dot lowers both
//    log J and log x by d log P, i.e. moves along the local const_fcl_gd line,
//    so d phi/d log P|_rate = -(d phi/d log J + d phi/d log x). This is a
//    property of the point, defined on every curve; on const_fcl_gd curves the
//    two statements coincide (P ~ 1/J there).
#pragma once

#include <utility>

#include "dst/common/protocol.hpp"

#include <cstdint>
#include <string>
#include <vector>

#include "dst/fitter/chi_law.hpp"
#include "dst/fitter/chi_model.hpp"
#include "dst/fitter/combination.hpp"

namespace dst::fitter {

struct PredictionModel {
  ChiLaw phic, k, m;           // binary fit (Eq. phic, eta-chi), or interpolation where undetermined
  CombinationLaw phi_phic;     // phic(chi) used in Eq. phi (the same as phic when copied from the binary fit)
  ChiLaw kprime;               // k'(chi) of Eq. phi (combination or piecewise linear)
  double phi_exponent = 0.45;
  ChiModel chi;
  // For the prediction bands: the covariance of chi (ln_x1, p1, a2, c2, a3, c3),
  // 6 x 6 row-major, empty if unknown; the laws carry their own (ChiLaw::covariance).
  std::vector<double> chi_covariance;
  // Covariance of phic, k and m together (PredictionLaws::covariance): when
  // present the three are drawn together, else each from its own block.
  std::vector<double> eta_laws_covariance;
  // Eq. phi uses the binary fit's phic law itself (dst fit clm --binary): a draw
  // moves both together, as the k' fit was made at that phic.
  bool phi_phic_is_phic = false;
};

// Reads a FIT.json produced by `dst fit clm --binary`: phic, k, m from its
// `laws` section (or, without one, its top-level combination keys). Throws
// std::invalid_argument "FIT.json: key 'phi_model.kprime_f': missing" etc.
PredictionModel LoadPredictionModel(const nlohmann::json& fit, const std::string& path);

// Prediction bands by a parametric bootstrap over the fit covariances: each
// draw takes every law (phic, k, m, k', and the six numbers of chi_f) from a
// normal distribution about its fitted values with the covariance FIT.json
// stores (already scaled by the Birge ratio, estimate.hpp), a combination
// law's exponent b drawn in ln b (the fit's own parameter, so b stays > 0).
// phic, k and m are drawn together from laws.covariance (they share the
// groups' correlated (phic, k, m)); k' and chi_f independently of them and of
// each other (separate fits of other data).
struct PredictionUncertainty {
  int samples = 0;
  std::uint64_t seed = 1;
  std::vector<std::string> drawn;  // "laws.phic", ..., "chi_f_model"
  std::vector<std::string> fixed;  // "laws.m: no covariance in FIT.json", ...
};
// `samples` models drawn from `model` (deterministic for one seed); fills `report`.
std::vector<PredictionModel> DrawModels(const PredictionModel& model, int samples, std::uint64_t seed,
                                         PredictionUncertainty* report);

// The curves a prediction can follow: the family protocols (dst::Protocol, whose
// table holds the keywords) along which f_cl/(P d) is a function of J alone.
enum class PredictionProtocol { kConstFclPd, kConstFclGd, kDFamily };
inline constexpr std::pair<PredictionProtocol, Protocol> kPredictionProtocols[] = {
    {PredictionProtocol::kConstFclPd, Protocol::kConstFclPd},
    {PredictionProtocol::kConstFclGd, Protocol::kConstFclGd},
    {PredictionProtocol::kDFamily, Protocol::kDFamily},
};
Protocol FamilyProtocol(PredictionProtocol p);
PredictionProtocol ParseProtocol(const std::string& name);  // throws std::invalid_argument
std::string ProtocolName(PredictionProtocol p);             // the family protocol's keyword
std::string ProtocolParameterName(PredictionProtocol p);   // fcl_pd, fcl_gd, alpha

struct CurveSpec {
  PredictionProtocol protocol = PredictionProtocol::kDFamily;
  double parameter = 0;  // fcl (const_fcl_pd), fcl_gd (const_fcl_gd) or alpha (d_family)
  double D = 1, J0 = 1e-3;
};

// f_cl/(P d) at J for a curve; 0 and inf are allowed (the two limits).
double FclPd(const CurveSpec& spec, double J);

struct CurvePoint {
  double J = 0, fcl = 0, chi_f = 0, phi = 0, eta = 0;
  double pressure = 0;  // P d / f_cl = 1/x (inf at x = 0)
  bool valid = true;    // phi < phic(chi_f): inside the divergence law
  int branch = 0;       // increments where d eta / d phi changes sign
  double dphi_dlogP = 0;  // d phi / d log P at fixed gamma-dot and f_cl (local)
  int negative_compressibility = 0;  // 1 where dphi_dlogP < 0
  int phi_falls_as_P_rises = 0;      // along the curve on the segment ending here: 1, 0, or -1 not applicable
  // The band of the drawn models (AddBands): 15.87 and 84.13 percentiles (one
  // sigma for a normal spread). A drawn model with phi >= phic has eta = inf
  // (jammed), so eta_hi is inf when more than 15.87 % of the draws jam there.
  // ln_eta_err = (ln eta_hi - ln eta_lo) / 2. NaN without draws.
  double chi_f_lo = kNaN, chi_f_hi = kNaN, phi_lo = kNaN, phi_hi = kNaN;
  double eta_lo = kNaN, eta_hi = kNaN, ln_eta_err = kNaN;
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
  bool along_curve_applicable = true;   // P varies along the curve
  std::vector<Range> negative_compressibility;  // fixed gamma-dot (paper's definition)
  std::vector<Range> phi_falls_as_P_rises;      // along the curve
  int invalid_points = 0;
};

// phi and chi_f of the model at one point of the (J, x) plane.
struct StatePoint {
  double chi_f, phi;
};
StatePoint ModelState(const PredictionModel& model, double x, double J);

std::vector<double> LogSpaced(double lo, double hi, int n);
Curve PredictCurve(const PredictionModel& model, const CurveSpec& spec, const std::vector<double>& J);
// Sets the band columns of every point of `curve` from the drawn models.
void AddBands(Curve& curve, const std::vector<PredictionModel>& draws);

// CSV with columns <param>,J,fcl,chi_f,phi,eta,pressure,branch,dphi_dlogP,
// negative_compressibility,phi_falls_as_P_rises,valid, then the band columns
// chi_f_lo,chi_f_hi,phi_lo,phi_hi,eta_lo,eta_hi,ln_eta_err.
std::string CurvesCsv(const std::vector<Curve>& curves);
nlohmann::json CurvesJson(const std::vector<Curve>& curves, const PredictionUncertainty& uncertainty = {});

}  // namespace dst::fitter
