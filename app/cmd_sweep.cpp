// dst check, dst make, dst status: the command-line face of the sweep library.
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "dst/sweep/check.hpp"

namespace dst::app {

namespace {

void register_check_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("check", "Validate run, family or workflow files without running anything");
  auto files = std::make_shared<std::vector<std::string>>();
  cmd->add_option("files", *files, "YAML files (run, family or workflow)")->required();
  cmd->callback([files] {
    bool all_ok = true;
    for (const std::string& file : *files) {
      sweep::CheckOutcome outcome = sweep::CheckFile(file);
      if (outcome.ok) {
        fmt::print("{}: ok ({})\n", file, outcome.kind);
      } else {
        all_ok = false;
        fmt::print(stderr, "{}\n", outcome.error);
      }
    }
    exit_code() = all_ok ? kExitOk : kExitBadInput;
  });
}

}  // namespace

void register_sweep_commands(CLI::App& app) { register_check_command(app); }

}  // namespace dst::app
