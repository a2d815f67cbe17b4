// dst fit binary | dst fit clm | dst fit synth-binary | dst predict.
// Only option parsing, provenance and exit codes live here; the fits are in
// the dst_fitter library.
#include <cmath>
#include <fmt/format.h>

#include <filesystem>
#include <limits>
#include <fstream>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "dst/version.hpp"
#include "dst/sweep/files.hpp"
#include "dst/fitter/binary_fit.hpp"
#include "dst/fitter/clm_fit.hpp"
#include "dst/fitter/hash.hpp"
#include "dst/fitter/predict.hpp"
#include "dst/fitter/synthetic.hpp"
#include "dst/fitter/table.hpp"

namespace dst::app {
namespace {

using nlohmann::json;

std::string command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
  return s;
}
// CLI11 does not keep argv; main's argv is not passed down, so we read
// /proc/self/cmdline (Linux) and fall back to a reconstruction.
std::string current_command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  std::string cur;
  for (char c : raw) {
    if (c == '\0') { args.push_back(cur); cur.clear(); } else cur += c;
  }
  if (!cur.empty()) args.push_back(cur);
  std::vector<char*> ptrs;
  for (auto& a : args) ptrs.push_back(a.data());
  return command_line(static_cast<int>(ptrs.size()), ptrs.data());
}

// Write-then-rename so an interrupted run never leaves a file that looks complete.
json provenance(const std::vector<std::string>& inputs) {
  json in = json::array();
  for (const auto& path : inputs) in.push_back({{"path", path}, {"fnv1a64", fitter::FileFnv1a64Hex(path)}});
  // One table: its own hash. Several: the hash of their hashes, in order.
  std::string joined;
  for (const auto& i : in) joined += i["fnv1a64"].get<std::string>();
  return {{"schema", "dst.fit"}, {"schema_version", 1}, {"command_line", current_command_line()},
          {"git_describe", kGitDescribe},
          {"inputs", in}, {"input_hash_algorithm", "fnv1a64"},
          {"input_hash", in.size() == 1 ? in[0]["fnv1a64"].get<std::string>() : fitter::Fnv1a64Hex(joined)}};
}

// Runs a command body, mapping the three error tiers to exit codes.
template <typename Body>
void run_guarded(Body body) {
  try {
    exit_code() = body();
  } catch (const fitter::TableError& e) {
    fmt::print(stderr, "{}\n", e.what());
    exit_code() = kExitBadInput;
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "dst: {}\n", e.what());
    exit_code() = kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "dst: error: {}\n", e.what());
    exit_code() = kExitFailure;
  }
}

struct BinaryArgs {
  std::string table, output, group_column, loss = "none";
  double loss_scale = 1.0;
  bool no_joint = false;
  bool ignore_phi_err = false;
  bool allow_undetermined = false;
  double max_J = 0.0;  // > 0: fit only rows with J <= max_J
  bool skip_invalid_rows = false;
};

void report_skipped(const std::vector<std::string>& skipped, json& out) {
  for (const auto& message : skipped) fmt::print(stderr, "{} (row skipped)\n", message);
  out["skipped_rows"] = skipped;
}

int run_fit_binary(const BinaryArgs& a) {
  auto table = fitter::Table::Read(a.table);
  std::size_t dropped_by_J = 0;
  if (a.max_J > 0) {
    const std::vector<double> J = table.NumericColumn("J");
    std::vector<bool> keep(J.size());
    for (std::size_t r = 0; r < J.size(); ++r) {
      keep[r] = J[r] <= a.max_J;
      dropped_by_J += !keep[r];
    }
    table.RetainRows(keep);
  }
  fitter::BinaryFitOptions options;
  options.group_column = fitter::ResolveGroupColumn(table, a.group_column);
  options.loss = fitter::ParseLoss(a.loss);
  if (!(a.loss_scale > 0)) throw std::invalid_argument(fmt::format("--loss-scale: {} must be > 0", a.loss_scale));
  options.loss_scale = a.loss_scale;
  options.joint = !a.no_joint;
  options.divergence.use_phi_errors = !a.ignore_phi_err;
  std::vector<std::string> skipped;
  const auto groups = fitter::ReadBinaryGroups(table, options.group_column, {a.skip_invalid_rows, &skipped});
  const auto fit = fitter::FitBinary(groups, options);
  json out = provenance({a.table});
  report_skipped(skipped, out);
  out["kind"] = "binary";
  out["loss"] = {{"name", a.loss}, {"scale", a.loss_scale}};
  if (a.max_J > 0) out["row_filter"] = {{"max_J", a.max_J}, {"rows_dropped", dropped_by_J}};
  out["phi_errors"] = a.ignore_phi_err ? "ignored (--ignore-phi-err)"
                                       : "propagated where the table has phi_err (effective variance, docs/fitting.md)";
  out.update(fitter::ToJson(fit));
  sweep::WriteFileAtomically(a.output, out.dump(2) + "\n");
  int undetermined = 0;
  for (const auto& g : fit.groups)
    if (!g.determined) {
      ++undetermined;
      fmt::print(stderr, "{}: group {}: not determined: {}\n", a.table, g.label, g.reason);
    }
  fmt::print(stderr, "{}: {} groups ({} not determined), method {}\n", a.output, fit.groups.size(),
             undetermined, fit.method);
  const json& laws = out["laws"];
  for (const char* name : {"phic", "k", "m"})
    if (laws[name].is_object() && laws[name]["form"] == "interpolated")
      fmt::print(stderr, "{}: predictions interpolate {}(chi) between the groups: {}\n", a.output, name,
                 laws[name]["reason"].get<std::string>());
  if (fit.method == "none") {
    fmt::print(stderr, "{}: combination fit not determined: {}\n", a.output, out.value("reason", ""));
    return a.allow_undetermined ? kExitOk : kExitFailure;
  }
  return kExitOk;
}

void register_fit_binary(CLI::App& fit) {
  auto args = std::make_shared<BinaryArgs>();
  auto* cmd = fit.add_subcommand("binary", "fit eta = k (phic - phi)^-m per group, then phic(chi), k(chi), m(chi)");
  cmd->add_option("table", args->table, "CSV with columns group (or frictional_fraction), chi_f, phi, eta [, eta_err]")
      ->required();
  cmd->add_option("-o,--output", args->output, "FIT.json to write")->required();
  cmd->add_option("--group-column", args->group_column, "column that names the groups (default: group, else frictional_fraction)");
  cmd->add_option("--loss", args->loss, "robust loss on the raw points: none, huber, cauchy")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  cmd->add_option("--loss-scale", args->loss_scale, "robust-loss scale in units of one residual error (default 1)");
  cmd->add_flag("--no-joint", args->no_joint, "skip the joint fit (two-stage only)");
  cmd->add_flag("--ignore-phi-err", args->ignore_phi_err,
                "weight points by eta_err only (by default a phi_err column is propagated: effective variance)");
  cmd->add_option("--max-J", args->max_J, "fit only rows with J <= this (Eq. eta-phi is a law near jamming)");
  cmd->add_flag("--allow-undetermined", args->allow_undetermined,
                "exit 0 when the laws are not determined (FIT.json says so), e.g. for exploratory sweeps");
  cmd->add_flag("--skip-invalid-rows", args->skip_invalid_rows,
                "drop rows with nan or out-of-range required cells (listed on stderr and in FIT.json) instead of failing");
  cmd->callback([args] { run_guarded([&] { return run_fit_binary(*args); }); });
}

struct SynthArgs {
  std::string output;
  std::uint64_t seed = 1;
  double noise = 0.03;
  int points = 20;
  bool no_errors = false;
};

void register_fit_synth(CLI::App& fit) {
  auto args = std::make_shared<SynthArgs>();
  auto* cmd = fit.add_subcommand("synth-binary", "write a synthetic binary table from known parameters (for tests and docs)");
  cmd->add_option("output", args->output, "CSV to write")->required();
  cmd->add_option("--seed", args->seed, "random seed");
  cmd->add_option("--noise", args->noise, "relative noise on eta (default 0.03)");
  cmd->add_option("--points", args->points, "points per group (default 20)");
  cmd->add_flag("--no-errors", args->no_errors, "omit the eta_err column");
  cmd->callback([args] {
    run_guarded([&] {
      std::mt19937_64 rng(args->seed);
      fitter::SyntheticBinaryOptions o;
      o.noise = args->noise;
      o.points_per_group = args->points;
      o.with_errors = !args->no_errors;
      const auto groups = fitter::SynthesizeBinary(fitter::BinaryTruth{}, o, rng);
      sweep::WriteFileAtomically(args->output, fitter::BinaryTableCsv(groups, o.with_errors));
      return kExitOk;
    });
  });
}

json read_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(fmt::format("{}:1:1: file: cannot open for reading", path));
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    throw std::invalid_argument(fmt::format("{}:1:{}: json: {}", path, e.byte, e.what()));
  }
}

struct ClmArgs {
  std::vector<std::string> tables;
  std::string output, binary, fcl_column = "fcl";
  double phi_exponent = 0.45;
  bool allow_undetermined = false;
  bool fit_phi_exponent = false;
  bool skip_invalid_rows = false;
};

int run_fit_clm(const ClmArgs& a) {
  std::vector<fitter::ClmRow> rows;
  std::vector<std::string> skipped;
  for (const auto& path : a.tables) {
    const auto part = fitter::ReadClmRows(fitter::Table::Read(path), a.fcl_column, {a.skip_invalid_rows, &skipped});
    rows.insert(rows.end(), part.begin(), part.end());
  }
  if (!(a.phi_exponent > 0)) throw std::invalid_argument(fmt::format("--phi-exponent: {} must be > 0", a.phi_exponent));
  fitter::PhiFitOptions phi_options;
  phi_options.exponent = a.phi_exponent;
  phi_options.fit_exponent = a.fit_phi_exponent;
  json binary;
  std::vector<std::string> inputs = a.tables;
  std::string phic_note;
  if (!a.binary.empty()) {
    binary = read_json_file(a.binary);
    if (!binary.contains("laws") || !binary["laws"].is_object())
      throw std::invalid_argument(fmt::format("{}: key 'laws': missing (written by an older `dst fit binary`: rerun it)", a.binary));
    // Validate all three before fitting anything.
    const auto laws = fitter::EtaLawsFromJson(binary["laws"], a.binary);
    // Eq. phi takes phic(chi) from the binary series when it has the combination form.
    if (laws.phic.form == fitter::ChiLawForm::kCombination)
      phi_options.fixed_phic = laws.phic.combination;
    else
      phic_note = "the binary phic law is interpolated, so Eq. phi fits its own phic(chi)";
  }
  const auto chi = fitter::FitChi(rows);
  const auto phi = fitter::FitPhi(rows, phi_options);
  json out = provenance(inputs);
  report_skipped(skipped, out);
  out["kind"] = "clm";
  out["fcl_column"] = a.fcl_column;
  out["chi_f_model"] = fitter::ToJson(chi);
  out["phi_model"] = fitter::ToJson(phi);
  out["solver"] = {{"chi_f", {{"termination", chi.method == "joint" ? chi.joint.solver.termination : "see chi_f_model.two_stage"},
                              {"iterations", chi.joint.solver.iterations}}},
                   {"phi", {{"termination", phi.solver.termination}, {"iterations", phi.solver.iterations}}}};
  out["reduced_chi2"] = {{"chi_f", chi.joint.solver.reduced_chi2}, {"phi", phi.solver.reduced_chi2}};
  if (!a.binary.empty()) {
    // Copy the binary laws so that `dst predict` needs this file only.
    json copied{{"path", a.binary}, {"fnv1a64", fitter::FileFnv1a64Hex(a.binary)},
                {"method", binary.value("method", "")}, {"input_hash", binary.value("input_hash", "")}};
    for (const char* key : {"phic_f", "phic_nf", "b_phic", "k_f", "k_nf", "b_k", "m_f", "m_nf", "b_m"}) {
      out[key] = binary[key];
      copied[key] = binary[key];
    }
    copied["laws"] = binary["laws"];
    out["laws"] = binary["laws"];
    out["binary"] = copied;
    if (!phic_note.empty()) out["phi_model"]["note"] = phic_note;
  }
  out["determined"] = chi.method != "none" && phi.determined && !a.binary.empty();
  sweep::WriteFileAtomically(a.output, out.dump(2) + "\n");
  for (const auto& g : chi.groups)
    if (!g.determined) fmt::print(stderr, "chi_f group fcl={}: not determined: {}\n", g.label, g.reason);
  fmt::print(stderr, "{}: chi_f fit method {}, phi fit {}\n", a.output, chi.method,
             phi.determined ? "determined" : "not determined: " + phi.reason);
  if (a.binary.empty()) fmt::print(stderr, "{}: no --binary: dst predict needs k(chi), m(chi) from a binary fit\n", a.output);
  return (chi.method != "none" && phi.determined) || a.allow_undetermined ? kExitOk : kExitFailure;
}

void register_fit_clm(CLI::App& fit) {
  auto args = std::make_shared<ClmArgs>();
  auto* cmd = fit.add_subcommand("clm", "fit chi_f(f_cl/Pd, J) and phi(chi_f, J) of a CLM series");
  cmd->add_option("tables", args->tables, "CSV tables with columns fcl (f_cl/Pd), J, chi_f, phi, eta")->required();
  cmd->add_option("-o,--output", args->output, "FIT.json to write")->required();
  cmd->add_option("--binary", args->binary, "FIT.json of `dst fit binary`: phic(chi), k(chi), m(chi)");
  cmd->add_option("--fcl-column", args->fcl_column, "column holding f_cl/(P d) (default fcl)");
  cmd->add_option("--phi-exponent", args->phi_exponent, "exponent e of phi = phic + k' J^e (default 0.45)");
  cmd->add_flag("--fit-phi-exponent", args->fit_phi_exponent, "fit e instead of fixing it");
  cmd->add_flag("--allow-undetermined", args->allow_undetermined,
                "exit 0 when the laws are not determined (FIT.json says so), e.g. for exploratory sweeps");
  cmd->add_flag("--skip-invalid-rows", args->skip_invalid_rows,
                "drop rows with nan or out-of-range required cells (listed on stderr and in FIT.json) instead of failing");
  cmd->callback([args] { run_guarded([&] { return run_fit_clm(*args); }); });
}

struct PredictArgs {
  std::string fit, output, protocol = "d_family", D = "1";
  std::vector<double> fcl, fcl_gd, alpha;
  double J0 = 1e-3, J_min = 1e-5, J_max = 1e-1;
  int points = 200;
  int samples = 200;        // drawn models for the bands (0: none)
  std::uint64_t seed = 1;   // of the draws
};

double parse_D(const std::string& text) {
  if (text == "inf" || text == "infinity" || text == "Inf") return std::numeric_limits<double>::infinity();
  char* end = nullptr;
  const double D = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !(D >= 0))
    throw std::invalid_argument(fmt::format("--D: '{}' must be a number >= 0 or inf", text));
  return D;
}

constexpr int kMaxPredictPoints = 100'000;
constexpr int kMaxPredictSamples = 100'000;

int run_predict(const PredictArgs& a) {
  const auto protocol = fitter::ParseProtocol(a.protocol);
  const std::vector<double>& params = protocol == fitter::PredictionProtocol::kConstFclPd   ? a.fcl
                                      : protocol == fitter::PredictionProtocol::kConstFclGd ? a.fcl_gd
                                                                                   : a.alpha;
  const char* option = protocol == fitter::PredictionProtocol::kConstFclPd   ? "--fcl"
                       : protocol == fitter::PredictionProtocol::kConstFclGd ? "--fcl-gd"
                                                                    : "--alpha";
  if (params.empty()) throw std::invalid_argument(fmt::format("{}: required by --protocol {}", option, a.protocol));
  for (double p : params) {
    if (std::isnan(p)) throw std::invalid_argument(fmt::format("{}: {} is not a number", option, p));
    if (protocol == fitter::PredictionProtocol::kDFamily && !std::isfinite(p))
      throw std::invalid_argument(fmt::format("{}: {} must be finite", option, p));
    if (protocol != fitter::PredictionProtocol::kDFamily && !(p >= 0))
      throw std::invalid_argument(fmt::format("{}: {} must be >= 0", option, p));
  }
  if (!(a.J0 > 0) || !std::isfinite(a.J0)) throw std::invalid_argument(fmt::format("--J0: {} must be finite and > 0", a.J0));
  for (const auto& [name, J] : {std::pair{"--J-min", a.J_min}, std::pair{"--J-max", a.J_max}})
    if (!std::isfinite(J)) throw std::invalid_argument(fmt::format("{}: {} must be finite", name, J));
  if (a.samples < 0 || a.samples == 1)
    throw std::invalid_argument(fmt::format("--samples: {} must be 0 (no bands) or at least 2", a.samples));
  // Bounded so that a typo cannot ask for gigabytes of curves or hours of draws.
  if (a.samples > kMaxPredictSamples)
    throw std::invalid_argument(fmt::format("--samples: {} must be at most {}", a.samples, kMaxPredictSamples));
  if (a.points < 2 || a.points > kMaxPredictPoints)
    throw std::invalid_argument(fmt::format("--points: {} must be in [2, {}]", a.points, kMaxPredictPoints));
  const auto J = fitter::LogSpaced(a.J_min, a.J_max, a.points);
  const double D = parse_D(a.D);
  // Options first, then the file: a usage error should not wait on a bad fit.
  const auto model = fitter::LoadPredictionModel(read_json_file(a.fit), a.fit);
  fitter::PredictionUncertainty uncertainty;
  const auto draws = fitter::DrawModels(model, a.samples, a.seed, &uncertainty);
  std::vector<fitter::Curve> curves;
  for (double p : params) {
    curves.push_back(fitter::PredictCurve(model, {protocol, p, D, a.J0}, J));
    fitter::AddBands(curves.back(), draws);
  }
  sweep::WriteFileAtomically(a.output, fitter::CurvesCsv(curves));
  json side = fitter::CurvesJson(curves, uncertainty);
  side["fit"] = {{"path", a.fit}, {"fnv1a64", fitter::FileFnv1a64Hex(a.fit)}};
  side["command_line"] = current_command_line();
  side["git_describe"] = kGitDescribe;
  sweep::WriteFileAtomically(a.output + ".json", side.dump(2) + "\n");
  int invalid = 0;
  for (const auto& c : curves) invalid += c.invalid_points;
  if (invalid > 0)
    fmt::print(stderr, "{}: {} points with phi >= phic(chi_f) (valid=0, eta NaN)\n", a.output, invalid);
  if (a.samples > 0)
    for (const auto& f : uncertainty.fixed) fmt::print(stderr, "{}: bands hold {}\n", a.output, f);
  return kExitOk;
}

void register_predict(CLI::App& app) {
  auto args = std::make_shared<PredictArgs>();
  auto* cmd = app.add_subcommand("predict", "Predict eta, phi, chi_f along curves of the (J, f_cl/Pd) plane");
  cmd->add_option("fit", args->fit, "FIT.json of `dst fit clm --binary ...`")->required();
  cmd->add_option("-o,--output", args->output, "CURVES.csv to write (sidecar CURVES.csv.json)")->required();
  cmd->add_option("--protocol", args->protocol, "const_fcl_pd, const_fcl_gd or d_family")
      ->check(CLI::IsMember({"const_fcl_pd", "const_fcl_gd", "d_family"}));
  cmd->add_option("--fcl", args->fcl, "f_cl/(P d) values (const_fcl_pd)")->delimiter(',');
  cmd->add_option("--fcl-gd", args->fcl_gd, "f_cl/(gamma-dot eta0 d) values (const_fcl_gd)")->delimiter(',');
  cmd->add_option("--alpha", args->alpha, "alpha values (d_family)")->delimiter(',')->allow_extra_args(false);
  cmd->add_option("--D", args->D, "D of Eq. D (d_family); 0 = frictional, inf = frictionless");
  cmd->add_option("--J0", args->J0, "reference J0 of Eq. D (default 1e-3)");
  cmd->add_option("--J-min", args->J_min, "smallest J (default 1e-5)");
  cmd->add_option("--J-max", args->J_max, "largest J (default 1e-1)");
  cmd->add_option("--points", args->points, "points per curve, log-spaced in J (default 200)");
  cmd->add_option("--samples", args->samples,
                  "models drawn from the fit covariances for the one-sigma bands (default 200; 0: no bands)");
  cmd->add_option("--seed", args->seed, "seed of those draws (default 1)");
  cmd->callback([args] { run_guarded([&] { return run_predict(*args); }); });
}

void register_fit_synth_clm(CLI::App& fit) {
  auto args = std::make_shared<SynthArgs>();
  auto* cmd = fit.add_subcommand("synth-clm", "write a synthetic CLM table from known parameters (for tests and docs)");
  cmd->add_option("output", args->output, "CSV to write")->required();
  cmd->add_option("--seed", args->seed, "random seed");
  cmd->add_option("--points", args->points, "points per f_cl/Pd group (default 12)");
  cmd->callback([args] {
    run_guarded([&] {
      std::mt19937_64 rng(args->seed);
      fitter::SyntheticClmOptions o;
      if (args->points != 20) o.points_per_group = args->points;
      sweep::WriteFileAtomically(args->output, fitter::ClmTableCsv(fitter::SynthesizeClm(fitter::ClmTruth{}, o, rng)));
      return kExitOk;
    });
  });
}

}  // namespace

void register_fit_commands(CLI::App& app) {
  auto* fit = app.add_subcommand("fit", "Fit tables of steady states (binary series, CLM series)");
  fit->require_subcommand(1);
  register_fit_binary(*fit);
  register_fit_clm(*fit);
  register_fit_synth(*fit);
  register_fit_synth_clm(*fit);
  register_predict(app);
}

}  // namespace dst::app
