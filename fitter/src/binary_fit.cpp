// Two-stage binary fit and the FIT.json body.
#include "dst/fitter/binary_fit.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numeric>
#include <optional>
#include <stdexcept>

namespace dst::fitter {
namespace {

double mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
double standard_error_of_mean(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double mu = mean(v);
  double ss = 0;
  for (double x : v) ss += (x - mu) * (x - mu);
  return std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
}

// Stage two: each quantity of the determined groups, weighted by its error.
// Within-group correlations of (phic, k, m) are ignored here; the joint fit
// accounts for them by fitting the raw points.
CombinationSet fit_two_stage(const std::vector<GroupFit>& groups) {
  std::vector<CombinationPoint> phic, k, m;
  for (const auto& g : groups) {
    if (!g.determined) continue;
    phic.push_back({g.chi, g.phic.value, g.phic.err});
    k.push_back({g.chi, g.k.value, g.k.err});
    m.push_back({g.chi, g.m.value, g.m.err});
  }
  CombinationSet set;
  set.phic = fit_combination("phic", phic, Loss::none, 1.0);
  set.k = fit_combination("k", k, Loss::none, 1.0);
  set.m = fit_combination("m", m, Loss::none, 1.0);
  return set;
}

nlohmann::json top_level_estimate(const CombinationFit* fit, const Estimate CombinationFit::*which) {
  if (fit == nullptr || !fit->determined)
    return {{"value", nullptr}, {"err", nullptr}, {"determined", false}};
  return to_json(fit->*which);
}

}  // namespace

const CombinationSet* BinaryFit::chosen() const {
  if (method == "joint") return &joint.laws;
  if (method == "two_stage") return &two_stage;
  return nullptr;
}

BinaryFit fit_binary(const std::vector<GroupData>& groups, const BinaryFitOptions& options) {
  BinaryFit fit;
  fit.group_column = options.group_column;
  DivergenceOptions divergence = options.divergence;
  divergence.loss = options.loss;
  divergence.loss_scale = options.loss_scale;
  for (const auto& g : groups)
    fit.groups.push_back(fit_divergence(g.label, mean(g.chi_f), standard_error_of_mean(g.chi_f),
                                        g.points, divergence));
  fit.two_stage = fit_two_stage(fit.groups);
  if (options.joint && fit.two_stage.determined()) {
    fit.joint = fit_joint(groups, fit.groups, fit.two_stage, options);
  } else {
    fit.joint.reason = options.joint ? "two-stage fit not determined: no seed for the joint fit"
                                     : "joint fit not requested";
  }
  if (!fit.joint.determined)
    for (auto* law : {&fit.joint.laws.phic, &fit.joint.laws.k, &fit.joint.laws.m}) {
      law->determined = false;
      if (law->reason.empty()) law->reason = fit.joint.reason;
    }
  fit.method = fit.joint.determined ? "joint" : fit.two_stage.determined() ? "two_stage" : "none";
  return fit;
}

PredictionLaws prediction_laws(const BinaryFit& fit) {
  PredictionLaws out;
  const CombinationSet* chosen = fit.chosen();
  struct Quantity {
    const char* name;
    std::optional<ChiLaw> PredictionLaws::*slot;
    const CombinationFit CombinationSet::*law;
    const Estimate GroupFit::*value;
  };
  const Quantity quantities[] = {{"phic", &PredictionLaws::phic, &CombinationSet::phic, &GroupFit::phic},
                                 {"k", &PredictionLaws::k, &CombinationSet::k, &GroupFit::k},
                                 {"m", &PredictionLaws::m, &CombinationSet::m, &GroupFit::m}};
  for (const auto& q : quantities) {
    const CombinationFit& two_stage = fit.two_stage.*q.law;
    if (chosen != nullptr && (chosen->*q.law).determined) {
      out.*q.slot = ChiLaw((chosen->*q.law).law(), fit.method);
    } else if (two_stage.determined) {
      out.*q.slot = ChiLaw(two_stage.law(), "two_stage");
    } else {
      std::vector<ChiLawKnot> knots;
      for (const auto& g : fit.groups)
        if (g.determined) knots.push_back({g.chi, (g.*q.value).value, (g.*q.value).err});
      try {
        out.*q.slot = interpolated_law(std::move(knots), fmt::format("combination law not determined: {}", two_stage.reason));
      } catch (const std::invalid_argument& e) {
        out.reason += fmt::format("{}{}: {}", out.reason.empty() ? "" : "; ", q.name, e.what());
      }
    }
  }
  return out;
}

nlohmann::json to_json(const PredictionLaws& laws) {
  nlohmann::json j{{"complete", laws.complete()},
                   {"note", "the law of each quantity that `dst fit clm` and `dst predict` use: the chosen combination "
                            "law, else the two-stage one, else interpolation between the determined groups"}};
  if (!laws.reason.empty()) j["reason"] = laws.reason;
  const std::pair<const char*, const std::optional<ChiLaw>*> named[] = {
      {"phic", &laws.phic}, {"k", &laws.k}, {"m", &laws.m}};
  for (const auto& [name, law] : named) j[name] = *law ? to_json(**law) : nlohmann::json();
  return j;
}

nlohmann::json to_json(const CombinationSet& laws) {
  return {{"phic", to_json(laws.phic)}, {"k", to_json(laws.k)}, {"m", to_json(laws.m)}};
}

nlohmann::json to_json(const BinaryFit& fit) {
  nlohmann::json j;
  j["method"] = fit.method;
  const CombinationSet* c = fit.chosen();
  j["determined"] = c != nullptr;
  const std::pair<const char*, const CombinationFit*> laws[] = {
      {"phic", c ? &c->phic : nullptr}, {"k", c ? &c->k : nullptr}, {"m", c ? &c->m : nullptr}};
  for (const auto& [name, law] : laws) {
    j[fmt::format("{}_f", name)] = top_level_estimate(law, &CombinationFit::frictional);
    j[fmt::format("{}_nf", name)] = top_level_estimate(law, &CombinationFit::frictionless);
    j[fmt::format("b_{}", name)] = top_level_estimate(law, &CombinationFit::b);
  }
  if (fit.method == "joint") {
    j["solver"] = {{"termination", fit.joint.solver.termination},
                   {"iterations", fit.joint.solver.iterations},
                   {"message", fit.joint.solver.message}};
    j["reduced_chi2"] = fit.joint.solver.reduced_chi2;
  } else if (fit.method == "two_stage") {
    // Three separate fits: report each termination and the largest chi2.
    j["solver"] = {{"termination", fmt::format("phic:{} k:{} m:{}", c->phic.solver.termination,
                                               c->k.solver.termination, c->m.solver.termination)},
                   {"iterations", c->phic.solver.iterations + c->k.solver.iterations + c->m.solver.iterations}};
    j["reduced_chi2"] = {{"phic", c->phic.solver.reduced_chi2}, {"k", c->k.solver.reduced_chi2},
                         {"m", c->m.solver.reduced_chi2}};
  } else {
    j["solver"] = {{"termination", "NOT_RUN"}, {"iterations", 0}};
    j["reduced_chi2"] = nullptr;
    j["reason"] = fmt::format("two-stage: {}; joint: {}",
                              !fit.two_stage.phic.determined ? fit.two_stage.phic.reason
                              : !fit.two_stage.k.determined  ? fit.two_stage.k.reason
                                                             : fit.two_stage.m.reason,
                              fit.joint.reason);
  }
  j["two_stage"] = to_json(fit.two_stage);
  j["two_stage"]["determined"] = fit.two_stage.determined();
  nlohmann::json joint = to_json(fit.joint.laws);
  joint["determined"] = fit.joint.determined;
  if (!fit.joint.determined) joint["reason"] = fit.joint.reason;
  joint["solver"] = to_json(fit.joint.solver);
  j["joint"] = joint;
  j["groups"] = nlohmann::json::array();
  for (const auto& g : fit.groups) j["groups"].push_back(to_json(g));
  j["group_column"] = fit.group_column;
  j["laws"] = to_json(prediction_laws(fit));
  return j;
}

}  // namespace dst::fitter
