// Binary-series fit (paper, section on constant chi_f): per-group divergence
// fits (Eq. eta-phi), then the combination laws phic(chi), k(chi), m(chi)
// (Eq. phic and eta-chi), both in two stages and jointly over all raw points.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dst/fitter/chi_law.hpp"
#include "dst/fitter/combination.hpp"
#include "dst/fitter/divergence_fit.hpp"
#include "dst/fitter/table.hpp"

namespace dst::fitter {

struct BinaryFitOptions {
  // Empty: "group" if the table has it, else "frictional_fraction" (sweep tables).
  std::string group_column;
  Loss loss = Loss::kNone;
  double loss_scale = 1.0;
  bool joint = true;
  DivergenceOptions divergence;
};

// The raw points of one group, as read from the table.
struct GroupData {
  std::string label;
  double sort_key = 0;  // numeric value of the label when it is a number
  std::vector<double> chi_f;
  std::vector<DivergencePoint> points;
};

// phic(chi), k(chi), m(chi) with their errors: the nine numbers of FIT.json.
struct CombinationSet {
  CombinationFit phic, k, m;
  bool determined() const { return phic.determined && k.determined && m.determined; }
};

struct JointFit {
  CombinationSet laws;  // same shape as the two-stage result
  std::vector<double> covariance;  // 9 x 9 of (phic, k, m laws' (y_f, y_nf, b)), row-major, scaled
  bool determined = false;
  std::string reason;
  SolverReport solver;
};

struct BinaryFit {
  std::string group_column;
  std::vector<GroupFit> groups;
  CombinationSet two_stage;
  JointFit joint;
  std::string method;  // "joint", "two_stage" or "none"
  const CombinationSet* Chosen() const;
};

// The law of each quantity that predictions use, chosen per quantity:
//  1. the combination law of the chosen method (joint, else two-stage);
//  2. else the two-stage combination law of that quantity if it is determined;
//  3. else the piecewise-linear interpolation of the determined groups' values
//     (ChiLaw::reason says why the combination law was not used).
// A law is absent only when fewer than two groups are determined.
struct PredictionLaws {
  std::optional<ChiLaw> phic, k, m;
  std::string reason;  // why a law is absent
  bool complete() const { return phic && k && m; }
  // Covariance of the three laws' numbers together, LawParameters(phic) then
  // k then m (chi_law.hpp), row-major; its diagonal blocks are the laws' own.
  // The joint fit gives it whole. Otherwise the laws are functions of the
  // groups' (phic, k, m), whose within-group covariances correlate them: by
  // linear propagation, Cov(law q, law r) = s_q s_r S_q C_qr S_r^T with S the
  // sensitivity (J^T W J)^-1 J^T W of a combination fit (the identity for
  // interpolated knots), s its Birge factor and C_qr the groups' cov(q, r).
  // Empty when the laws are incomplete.
  std::vector<double> covariance;
};
PredictionLaws PredictionLawsOf(const BinaryFit& fit);
nlohmann::json ToJson(const PredictionLaws& laws);

// Reads and validates the binary table: required columns group, chi_f, phi,
// eta; optional eta_err. Throws TableError naming file:line:col.
std::vector<GroupData> ReadBinaryGroups(const Table& table, const std::string& group_column,
                                          const RowPolicy& policy = {});
std::string ResolveGroupColumn(const Table& table, const std::string& requested);

BinaryFit FitBinary(const std::vector<GroupData>& groups, const BinaryFitOptions& options);
JointFit FitJoint(const std::vector<GroupData>& groups, const std::vector<GroupFit>& group_fits,
                   const CombinationSet& seed, const BinaryFitOptions& options);

// The JSON body of a binary fit (without the provenance keys added by the app).
nlohmann::json ToJson(const BinaryFit& fit);
nlohmann::json ToJson(const CombinationSet& laws);

}  // namespace dst::fitter
