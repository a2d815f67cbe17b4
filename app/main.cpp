#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "commands.hpp"
#include "dst/engine/config.hpp"
#include "dst/version.hpp"

namespace dst::app {
int& exit_code() {
  static int code = kExitOk;
  return code;
}
std::vector<std::string>& command_line() {
  static std::vector<std::string> args;
  return args;
}
}  // namespace dst::app

int main(int argc, char** argv) {
  dst::app::command_line().assign(argv, argv + argc);
  CLI::App app{"dst: discontinuous shear thickening of dense suspensions under pressure"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("dst ") + dst::kGitDescribe + " (physics version " +
                                        std::to_string(dst::kPhysicsVersion) + ")");
  dst::app::register_run_commands(app);
  dst::app::register_fit_commands(app);
  dst::app::register_sweep_commands(app);
  dst::app::register_bench_commands(app);
  dst::app::register_export_commands(app);
  dst::app::register_plot_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : dst::app::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dst: error: %s\n", e.what());
    return dst::app::kExitFailure;
  }
  return dst::app::exit_code();
}
