#include "dst/fitter/synthetic.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace dst::fitter {

std::vector<GroupData> SynthesizeBinary(const BinaryTruth& truth, const SyntheticBinaryOptions& options,
                                         std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<GroupData> groups;
  for (double chi : options.chi) {
    GroupData g;
    g.label = fmt::format("{:g}", chi);
    g.sort_key = chi;
    const double phic = truth.phic(chi), k = truth.k(chi), m = truth.m(chi);
    const double widest = phic - options.phi_min;
    for (int i = 0; i < options.points_per_group; ++i) {
      const double t = options.points_per_group > 1 ? double(i) / (options.points_per_group - 1) : 0.0;
      const double gap = options.closest_gap * std::pow(widest / options.closest_gap, t);
      const double eta = k * std::pow(gap, -m) * std::exp(options.noise * gauss(rng));
      // eta belongs to the true phi; the table records phi as measured, with its error.
      const double phi = phic - gap + (options.phi_noise > 0 ? options.phi_noise * gauss(rng) : 0.0);
      g.chi_f.push_back(chi);
      g.points.push_back({phi, eta, options.with_errors ? options.noise * eta : kNaN,
                          options.with_errors && options.phi_noise > 0 ? options.phi_noise : kNaN, ""});
    }
    groups.push_back(std::move(g));
  }
  return groups;
}

std::string BinaryTableCsv(const std::vector<GroupData>& groups, bool with_errors) {
  std::string out = "# synthetic binary series: eta in units of eta0\n";
  out += with_errors ? "group,chi_f,phi,eta,eta_err\n" : "group,chi_f,phi,eta\n";
  for (const auto& g : groups)
    for (std::size_t i = 0; i < g.points.size(); ++i) {
      const auto& p = g.points[i];
      out += fmt::format("{},{:.17g},{:.17g},{:.17g}", g.label, g.chi_f[i], p.phi, p.eta);
      out += with_errors ? fmt::format(",{:.17g}\n", p.eta_err) : "\n";
    }
  return out;
}

std::vector<ClmRow> SynthesizeClm(const ClmTruth& truth, const SyntheticClmOptions& options, std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<ClmRow> rows;
  for (double x : options.fcl)
    for (int i = 0; i < options.points_per_group; ++i) {
      const double t = double(i) / (options.points_per_group - 1);
      const double J = options.J_min * std::pow(options.J_max / options.J_min, t);
      const double chi = truth.chi(x, J);
      const double phic = truth.binary.phic(chi);
      const double phi = phic + truth.kprime(chi) * std::pow(J, truth.phi_exponent);
      const double eta = truth.binary.k(chi) * std::pow(phic - phi, -truth.binary.m(chi));
      ClmRow row;
      row.fcl = x;
      row.J = J;
      row.chi_f = std::clamp(chi + options.chi_noise * gauss(rng), 0.0, 1.0);
      row.phi = phi + options.phi_noise * gauss(rng);
      row.eta = eta * std::exp(options.eta_noise * gauss(rng));
      rows.push_back(row);
    }
  return rows;
}

std::string ClmTableCsv(const std::vector<ClmRow>& rows) {
  std::string out = "# synthetic CLM series: fcl = f_cl/(P d), eta in units of eta0\nfcl,J,chi_f,phi,eta\n";
  for (const auto& r : rows)
    out += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", r.fcl, r.J, r.chi_f, r.phi, r.eta);
  return out;
}

}  // namespace dst::fitter
