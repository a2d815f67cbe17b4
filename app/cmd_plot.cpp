// dst plot RUN.h5 [-o PNG]: a quick look at one run (scripts/plot_run.py, through
// python/dst_results): sigma_xy, phi and chi_f against strain with the measured
// window shaded, and the velocity profile.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "dst/engine/run_file.hpp"

#ifndef DST_PLOT_SCRIPT
#error "DST_PLOT_SCRIPT (the path of scripts/plot_run.py) is set by app/CMakeLists.txt"
#endif

namespace dst::app {

namespace {

// The interpreter the figure targets of dst make use too (Debian's, with matplotlib).
constexpr const char* kPython = "/usr/bin/python3";

struct PlotArgs {
  std::string file;
  std::string output;
};

int PlotCommand(const PlotArgs& args) {
  std::error_code ec;
  if (!std::filesystem::exists(args.file, ec)) {
    std::fprintf(stderr, "dst plot: %s: no such file\n", args.file.c_str());
    return kExitBadInput;
  }
  if (std::string why; !IsRunFile(args.file, &why)) {
    if (why.find(args.file) == std::string::npos) why = args.file + ": " + why;
    std::fprintf(stderr, "dst plot: %s\n", why.c_str());
    return kExitBadInput;
  }
  const std::string script = DST_PLOT_SCRIPT;
  if (!std::filesystem::is_regular_file(script, ec)) {
    std::fprintf(stderr,
                 "dst plot: the plotting script %s is missing (this dst was configured from the source tree "
                 "that held it; rebuild from a checkout that has scripts/plot_run.py)\n",
                 script.c_str());
    return kExitFailure;
  }
  if (::access(kPython, X_OK) != 0) {
    std::fprintf(stderr, "dst plot: %s is not there (install python3-matplotlib and python3-h5py)\n", kPython);
    return kExitFailure;
  }
  std::vector<std::string> argv = {kPython, script, args.file};
  if (!args.output.empty()) argv.insert(argv.end(), {"-o", args.output});
  std::vector<char*> pointers;
  for (std::string& a : argv) pointers.push_back(a.data());
  pointers.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  ::execv(kPython, pointers.data());  // returns only on failure
  std::fprintf(stderr, "dst plot: cannot start %s: %s\n", kPython, std::strerror(errno));
  return kExitFailure;
}

}  // namespace

void register_plot_commands(CLI::App& app) {
  auto args = std::make_shared<PlotArgs>();
  auto* cmd = app.add_subcommand(
      "plot", "Plot one run file: sigma_xy, phi, chi_f against strain (measured window shaded) and the velocity profile");
  cmd->add_option("file", args->file, "run.h5 (or checkpoint.h5)")->required();
  cmd->add_option("-o,--output", args->output, "PNG to write (default: next to the run file, RUN.png)");
  cmd->callback([args] { exit_code() = PlotCommand(*args); });
}

}  // namespace dst::app
