// dst fit binary | dst fit clm | dst fit synth-binary | dst predict.
// Only option parsing, provenance and exit codes live here; the fits are in
// the dst_fitter library.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "dst/fitter/binary_fit.hpp"
#include "dst/fitter/hash.hpp"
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
void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(fmt::format("{}: cannot open for writing", tmp));
    out << text;
    if (!out) throw std::runtime_error(fmt::format("{}: write failed", tmp));
  }
  std::filesystem::rename(tmp, path);
}

json provenance(const std::vector<std::string>& inputs) {
  json in = json::array();
  for (const auto& path : inputs) in.push_back({{"path", path}, {"fnv1a64", fitter::file_fnv1a64_hex(path)}});
  return {{"schema", "dst.fit"}, {"schema_version", 1}, {"command_line", current_command_line()},
          {"inputs", in}, {"input_hash", in.size() == 1 ? in[0]["fnv1a64"] : json(nullptr)}};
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
};

int run_fit_binary(const BinaryArgs& a) {
  const auto table = fitter::Table::read(a.table);
  fitter::BinaryFitOptions options;
  options.group_column = fitter::resolve_group_column(table, a.group_column);
  options.loss = fitter::parse_loss(a.loss);
  if (!(a.loss_scale > 0)) throw std::invalid_argument(fmt::format("--loss-scale: {} must be > 0", a.loss_scale));
  options.loss_scale = a.loss_scale;
  options.joint = !a.no_joint;
  const auto groups = fitter::read_binary_groups(table, options.group_column);
  const auto fit = fitter::fit_binary(groups, options);
  json out = provenance({a.table});
  out["kind"] = "binary";
  out["loss"] = {{"name", a.loss}, {"scale", a.loss_scale}};
  out.update(fitter::to_json(fit));
  write_atomically(a.output, out.dump(2) + "\n");
  int undetermined = 0;
  for (const auto& g : fit.groups)
    if (!g.determined) {
      ++undetermined;
      fmt::print(stderr, "{}: group {}: not determined: {}\n", a.table, g.label, g.reason);
    }
  fmt::print(stderr, "{}: {} groups ({} not determined), method {}\n", a.output, fit.groups.size(),
             undetermined, fit.method);
  if (fit.method == "none") {
    fmt::print(stderr, "{}: combination fit not determined: {}\n", a.output, out.value("reason", ""));
    return kExitFailure;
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
      const auto groups = fitter::synthesize_binary(fitter::BinaryTruth{}, o, rng);
      write_atomically(args->output, fitter::binary_table_csv(groups, o.with_errors));
      return kExitOk;
    });
  });
}

}  // namespace

void register_fit_commands(CLI::App& app) {
  auto* fit = app.add_subcommand("fit", "fit tables of steady states (binary series, CLM series)");
  fit->require_subcommand(1);
  register_fit_binary(*fit);
  register_fit_synth(*fit);
}

}  // namespace dst::app
