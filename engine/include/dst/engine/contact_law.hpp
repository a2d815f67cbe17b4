// The contact law, one small unit per piece (LAMMPS GRANULAR style): geometry is
// computed once per pair, then the normal law, then the friction rule gives mu_ij,
// then the tangential spring with its Coulomb cap. The fast kernel and the plain
// reference implementation both call these functions, so they share the physics.
#pragma once

#include <cmath>
#include <cstddef>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <string_view>

#include "dst/engine/config.hpp"

namespace dst::contact {

// ---- normal law: linear spring f_n = k_n delta_n (issue 2, model item 3) ----
inline double NormalForce(double kn, double overlap) { return kn * overlap; }

// ---- friction rules: mu_ij from the normal force and the two disks' mu_i ----
struct FrictionlessRule {
  double operator()(double /*fn*/, double /*mu_i*/, double /*mu_j*/) const { return 0.0; }
};
struct ConstantRule {
  double mu;
  double operator()(double, double, double) const { return mu; }
};
// Critical Load Model, paper Eq. (1): frictional only while f_n > f_cl. Unlike
// LF_DEM (|f_t| <= mu (f_n - f_cl)) the paper caps |f_t| <= mu f_n above f_cl.
struct CriticalLoadRule {
  double mu;
  double critical_load;  // f_cl, a force in the run's units
  double operator()(double fn, double, double) const { return fn > critical_load ? mu : 0.0; }
};
// LF_DEM's reading of the Critical Load Model (Mari, Seto, Morris & Denn, J. Rheol.
// 58, 1693 (2014)): frictional above f_cl with the Coulomb cap |f_t| <= mu (f_n -
// f_cl), i.e. mu_ij f_n = mu (f_n - f_cl): the friction grows from zero at the
// switch instead of jumping to mu f_n. Not the paper's model; kept to test how much
// of the CLM's excess over the binary law (results/README.md) the jump makes.
struct CriticalLoadShiftedRule {
  double mu;
  double critical_load;  // f_cl, a force in the run's units
  double operator()(double fn, double, double) const {
    return fn > critical_load ? mu * (1.0 - critical_load / fn) : 0.0;
  }
};
// Binary mixture: mu_ij = sqrt(mu_i mu_j), so only two frictional disks (or a
// frictional disk and a wall) make a frictional contact; chi_f ~ N_f^2.
struct BinaryRule {
  double operator()(double, double mu_i, double mu_j) const { return std::sqrt(mu_i * mu_j); }
};

// Registration table, the one source of keyword <-> model: ToString, the run-file
// loader (sweep/src/run_file.cpp) and the schema's friction.model enum (a test
// compares them) all follow it. Rows in enum order (checked below). Adding a
// rule: see ARCHITECTURE.md.
struct FrictionRuleEntry {
  const char* keyword;
  FrictionModel model;
  const char* summary;
};
inline constexpr FrictionRuleEntry kFrictionRules[] = {
    {"frictionless", FrictionModel::kFrictionless, "mu_ij = 0"},
    {"constant", FrictionModel::kConstant, "mu_ij = friction.mu"},
    {"clm", FrictionModel::kCriticalLoad, "mu_ij = friction.mu if f_n > friction.fcl else 0"},
    {"binary", FrictionModel::kBinary,
     "mu_ij = sqrt(mu_i mu_j); friction.frictional_fraction of the disks have mu_i = mu"},
    {"clm_shifted", FrictionModel::kCriticalLoadShifted,
     "mu_ij = friction.mu (1 - friction.fcl / f_n) if f_n > friction.fcl else 0 (LF_DEM's cap mu (f_n - f_cl))"},
};
constexpr bool FrictionRulesInEnumOrder() {
  for (std::size_t k = 0; k < std::size(kFrictionRules); ++k)
    if (static_cast<std::size_t>(kFrictionRules[k].model) != k) return false;
  return true;
}
static_assert(FrictionRulesInEnumOrder(), "kFrictionRules: one row per FrictionModel, in enum order");

std::optional<FrictionModel> FrictionModelFromKeyword(std::string_view keyword);
// The table's keyword of m ("?" for a value outside the enum).
const char* FrictionKeyword(FrictionModel m);

// The one dispatch of a model to its rule: calls f(rule) with the rule object of
// model (mu, and the critical load f_cl as a force in the internal units) and returns what f returns. The fast
// kernel (dynamics.cpp) and the reference model (reference_model.cpp) both
// dispatch here. The switch lists every model (-Werror=switch in the engine), so
// a new enum value does not build until it is dispatched; a value outside the
// enum is a programmer's bug (std::logic_error).
template <class F>
decltype(auto) WithFrictionRule(FrictionModel model, double mu, double critical_load, F&& f);

// ---- tangential spring with history and Coulomb cap ----
// xi is the tangential spring elongation (on disk i, f_t = -k_t xi). Each step:
//  (a) rotate xi into the current tangent plane keeping its length (the normal
//      has turned since the last step): xi <- |xi| (xi - (xi.n) n)/|xi - (xi.n) n|,
//  (b) integrate the relative tangential velocity at the contact point:
//      xi <- xi + v_t dt, v_t = v_rel - (v_rel.n) n,
//  (c) Coulomb cap: if k_t |xi| > mu f_n, slide: xi <- -(mu f_n / k_t) f_t/|f_t|,
//      so that |f_t| = mu f_n exactly.
// This is the Cundall-Strack spring (Cundall & Strack, Geotechnique 29, 47 (1979);
// as in Luding, Granular Matter 10, 235 (2008), Eqs. 13-16, and LAMMPS
// gran/hooke/history, whose step (a) rescales the projected spring the same way).
struct TangentialResult {
  double ftx, fty;  // tangential force on disk i
  bool sliding;
};
inline TangentialResult TangentialSpring(double& xi_x, double& xi_y, double nx, double ny,
                                         double vtx, double vty, double dt, double kt,
                                         double mu_ij, double fn) {
  if (mu_ij <= 0.0 || kt <= 0.0) {
    // A frictionless contact carries no tangential force and keeps no memory:
    // the spring is reset (CLM below f_cl, frictionless disks of a binary mix).
    xi_x = 0.0;
    xi_y = 0.0;
    return {0.0, 0.0, false};
  }
  const double old_len2 = xi_x * xi_x + xi_y * xi_y;
  const double xn = xi_x * nx + xi_y * ny;
  double px = xi_x - xn * nx, py = xi_y - xn * ny;
  const double new_len2 = px * px + py * py;
  if (new_len2 > 0.0) {
    const double scale = std::sqrt(old_len2 / new_len2);
    px *= scale;
    py *= scale;
  }
  xi_x = px + vtx * dt;
  xi_y = py + vty * dt;
  double ftx = -kt * xi_x, fty = -kt * xi_y;
  const double ft2 = ftx * ftx + fty * fty;
  const double cap = mu_ij * fn;
  if (ft2 > cap * cap) {
    const double s = cap / std::sqrt(ft2);
    ftx *= s;
    fty *= s;
    xi_x = -ftx / kt;
    xi_y = -fty / kt;
    return {ftx, fty, true};
  }
  return {ftx, fty, false};
}

template <class F>
decltype(auto) WithFrictionRule(FrictionModel model, double mu, double critical_load, F&& f) {
  switch (model) {
    case FrictionModel::kFrictionless: return f(FrictionlessRule{});
    case FrictionModel::kConstant: return f(ConstantRule{mu});
    case FrictionModel::kCriticalLoad: return f(CriticalLoadRule{mu, critical_load});
    case FrictionModel::kBinary: return f(BinaryRule{});
    case FrictionModel::kCriticalLoadShifted: return f(CriticalLoadShiftedRule{mu, critical_load});
  }
  throw std::logic_error("WithFrictionRule: FrictionModel value outside the enum");
}

}  // namespace dst::contact
