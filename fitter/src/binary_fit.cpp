// Two-stage binary fit and the FIT.json body.
#include "dst/fitter/binary_fit.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <stdexcept>

namespace dst::fitter {
namespace {

double Mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
double StandardErrorOfMean(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double mu = Mean(v);
  double ss = 0;
  for (double x : v) ss += (x - mu) * (x - mu);
  return std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
}

// Stage two: each quantity of the determined groups, weighted by its error.
// Within-group correlations of (phic, k, m) are ignored here; the joint fit
// accounts for them by fitting the raw points.
CombinationSet FitTwoStage(const std::vector<GroupFit>& groups) {
  std::vector<CombinationPoint> phic, k, m;
  for (const auto& g : groups) {
    if (!g.determined) continue;
    phic.push_back({g.chi, g.phic.value, g.phic.err});
    k.push_back({g.chi, g.k.value, g.k.err});
    m.push_back({g.chi, g.m.value, g.m.err});
  }
  CombinationSet set;
  set.phic = FitCombinationWithSystematics("phic", phic);
  set.k = FitCombinationWithSystematics("k", k);
  set.m = FitCombinationWithSystematics("m", m);
  return set;
}

nlohmann::json TopLevelEstimate(const CombinationFit* fit, const Estimate CombinationFit::*which) {
  if (fit == nullptr || !fit->determined)
    return {{"value", nullptr}, {"err", nullptr}, {"determined", false}};
  return ToJson(fit->*which);
}

}  // namespace

const CombinationSet* BinaryFit::Chosen() const {
  if (method == "joint") return &joint.laws;
  if (method == "two_stage") return &two_stage;
  return nullptr;
}

BinaryFit FitBinary(const std::vector<GroupData>& groups, const BinaryFitOptions& options) {
  BinaryFit fit;
  fit.group_column = options.group_column;
  DivergenceOptions divergence = options.divergence;
  divergence.loss = options.loss;
  divergence.loss_scale = options.loss_scale;
  for (const auto& g : groups)
    fit.groups.push_back(FitDivergence(g.label, Mean(g.chi_f), StandardErrorOfMean(g.chi_f),
                                        g.points, divergence));
  fit.two_stage = FitTwoStage(fit.groups);
  if (options.joint && fit.two_stage.determined()) {
    fit.joint = FitJoint(groups, fit.groups, fit.two_stage, options);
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

namespace {

// Sensitivity d(law numbers)/d(group values) of one quantity's law over the
// determined groups (in fit.groups order), and the Birge factor of that law.
struct Sensitivity {
  Eigen::MatrixXd S;  // parameters x groups
  double scale = 1.0;
};

// A weighted combination fit y_g ~ y_f chi^b + y_nf (1 - chi^b) at its optimum:
// S = (J^T W J)^-1 J^T W, J_g = (chi^b, 1 - chi^b, (y_f - y_nf) chi^b ln chi),
// W = diag(1/err_g^2), the linearised map from the group values to (y_f, y_nf, b).
Sensitivity CombinationSensitivity(const CombinationFit& law, const std::vector<double>& chi,
                                    const std::vector<double>& err) {
  const int n = static_cast<int>(chi.size());
  Eigen::MatrixXd J(n, 3);
  Eigen::VectorXd w(n);
  for (int g = 0; g < n; ++g) {
    const double c = std::clamp(chi[g], 0.0, 1.0), h = c > 0 ? std::pow(c, law.b.value) : 0.0;
    J(g, 0) = h;
    J(g, 1) = 1 - h;
    J(g, 2) = c > 0 ? (law.frictional.value - law.frictionless.value) * h * std::log(c) : 0.0;
    w(g) = 1.0 / (err[g] * err[g]);
  }
  const Eigen::MatrixXd JtW = J.transpose() * w.asDiagonal();
  return {(JtW * J).inverse() * JtW, law.solver.error_scale};
}

// Interpolated knots are the groups' values sorted by chi.
Sensitivity KnotSensitivity(const std::vector<double>& chi) {
  const int n = static_cast<int>(chi.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return chi[a] < chi[b]; });
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) S(i, order[i]) = 1.0;
  return {S, 1.0};
}

// The groups' (phic, k, m) covariance, from their (phic, log k, m): d k = k d log k.
double GroupCovariance(const GroupFit& g, int q, int r) {
  const double unit[3] = {1.0, g.k.value, 1.0};
  return unit[q] * unit[r] * g.covariance[q * 3 + r];
}

std::vector<double> LawCovariance(const BinaryFit& fit, const PredictionLaws& laws) {
  const ChiLaw* law[3] = {&*laws.phic, &*laws.k, &*laws.m};
  int size[3], offset[3], total = 0;
  for (int q = 0; q < 3; ++q) {
    size[q] = static_cast<int>(LawParameters(*law[q]).size());
    offset[q] = total;
    total += size[q];
  }
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(total, total);
  const bool all_joint = fit.method == "joint" && !fit.joint.covariance.empty() &&
                         law[0]->source == "joint" && law[1]->source == "joint" && law[2]->source == "joint";
  if (all_joint) {
    for (int i = 0; i < 9; ++i)
      for (int j = 0; j < 9; ++j) cov(i, j) = fit.joint.covariance[i * 9 + j];
  } else {
    std::vector<const GroupFit*> groups;
    std::vector<double> chi;
    for (const auto& g : fit.groups)
      if (g.determined && g.covariance.size() == 9) {
        groups.push_back(&g);
        chi.push_back(g.chi);
      }
    const CombinationFit* two_stage[3] = {&fit.two_stage.phic, &fit.two_stage.k, &fit.two_stage.m};
    const Estimate GroupFit::*value[3] = {&GroupFit::phic, &GroupFit::k, &GroupFit::m};
    Sensitivity sens[3];
    for (int q = 0; q < 3; ++q) {
      if (law[q]->form == ChiLawForm::kInterpolated) {
        sens[q] = KnotSensitivity(chi);
      } else if (law[q]->source == "two_stage") {
        std::vector<double> err;
        for (const auto* g : groups) err.push_back(((*g).*value[q]).err);
        sens[q] = CombinationSensitivity(*two_stage[q], chi, err);
      } else {
        return {};  // a joint law beside a two-stage one: no common linearisation
      }
      if (sens[q].S.rows() != size[q]) return {};
    }
    const int n = static_cast<int>(groups.size());
    for (int q = 0; q < 3; ++q)
      for (int r = 0; r < 3; ++r) {
        Eigen::VectorXd c(n);
        for (int g = 0; g < n; ++g) c(g) = GroupCovariance(*groups[g], q, r);
        const double scale = sens[q].scale * sens[r].scale;
        cov.block(offset[q], offset[r], size[q], size[r]) = scale * sens[q].S * c.asDiagonal() * sens[r].S.transpose();
      }
  }
  std::vector<double> out(static_cast<std::size_t>(total * total));
  for (int i = 0; i < total; ++i)
    for (int j = 0; j < total; ++j) out[i * total + j] = 0.5 * (cov(i, j) + cov(j, i));
  return out;
}

}  // namespace

PredictionLaws PredictionLawsOf(const BinaryFit& fit) {
  PredictionLaws out;
  const CombinationSet* chosen = fit.Chosen();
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
      (*(out.*q.slot)).covariance = (chosen->*q.law).covariance;
    } else if (two_stage.determined) {
      out.*q.slot = ChiLaw(two_stage.law(), "two_stage");
      (*(out.*q.slot)).covariance = two_stage.covariance;
    } else {
      std::vector<ChiLawKnot> knots;
      for (const auto& g : fit.groups)
        if (g.determined) knots.push_back({g.chi, (g.*q.value).value, (g.*q.value).err});
      try {
        auto law = InterpolatedLaw(std::move(knots), fmt::format("combination law not determined: {}", two_stage.reason));
        // The groups are fitted separately, so their values are independent.
        const std::size_t n = law.knots.size();
        law.covariance.assign(n * n, 0.0);
        for (std::size_t i = 0; i < n; ++i) law.covariance[i * n + i] = law.knots[i].err * law.knots[i].err;
        out.*q.slot = std::move(law);
      } catch (const std::invalid_argument& e) {
        out.reason += fmt::format("{}{}: {}", out.reason.empty() ? "" : "; ", q.name, e.what());
      }
    }
  }
  if (out.complete()) out.covariance = LawCovariance(fit, out);
  return out;
}

nlohmann::json ToJson(const PredictionLaws& laws) {
  nlohmann::json j{{"complete", laws.complete()},
                   {"note", "the law of each quantity that `dst fit clm` and `dst predict` use: the chosen combination "
                            "law, else the two-stage one, else interpolation between the determined groups"}};
  if (!laws.reason.empty()) j["reason"] = laws.reason;
  const std::pair<const char*, const std::optional<ChiLaw>*> named[] = {
      {"phic", &laws.phic}, {"k", &laws.k}, {"m", &laws.m}};
  for (const auto& [name, law] : named) j[name] = *law ? ToJson(**law) : nlohmann::json();
  if (!laws.covariance.empty()) {
    j["covariance"] = laws.covariance;
    j["covariance_order"] = "the numbers of laws phic, k, m in turn: (frictional, frictionless, b) of a combination "
                            "law, the knot values of an interpolated one";
  }
  return j;
}

nlohmann::json ToJson(const CombinationSet& laws) {
  return {{"phic", ToJson(laws.phic)}, {"k", ToJson(laws.k)}, {"m", ToJson(laws.m)}};
}

nlohmann::json ToJson(const BinaryFit& fit) {
  nlohmann::json j;
  j["method"] = fit.method;
  const CombinationSet* c = fit.Chosen();
  j["determined"] = c != nullptr;
  const std::pair<const char*, const CombinationFit*> laws[] = {
      {"phic", c ? &c->phic : nullptr}, {"k", c ? &c->k : nullptr}, {"m", c ? &c->m : nullptr}};
  for (const auto& [name, law] : laws) {
    j[fmt::format("{}_f", name)] = TopLevelEstimate(law, &CombinationFit::frictional);
    j[fmt::format("{}_nf", name)] = TopLevelEstimate(law, &CombinationFit::frictionless);
    j[fmt::format("b_{}", name)] = TopLevelEstimate(law, &CombinationFit::b);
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
  j["two_stage"] = ToJson(fit.two_stage);
  j["two_stage"]["determined"] = fit.two_stage.determined();
  nlohmann::json joint = ToJson(fit.joint.laws);
  joint["determined"] = fit.joint.determined;
  if (!fit.joint.determined) joint["reason"] = fit.joint.reason;
  joint["solver"] = ToJson(fit.joint.solver);
  j["joint"] = joint;
  j["groups"] = nlohmann::json::array();
  for (const auto& g : fit.groups) j["groups"].push_back(ToJson(g));
  j["group_column"] = fit.group_column;
  j["laws"] = ToJson(PredictionLawsOf(fit));
  return j;
}

}  // namespace dst::fitter
