// Each dst subcommand family registers itself on the CLI11 app. Only app/ knows
// the command line; each register_* function turns options into library calls.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace dst::app {

// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // a run or step failed (blow-up, I/O)
inline constexpr int kExitBadInput = 2;  // configuration or table rejected before work began

void register_run_commands(CLI::App& app);    // dst run, dst show       (cmd_run.cpp)
void register_fit_commands(CLI::App& app);    // dst fit, dst predict    (cmd_fit.cpp)
void register_sweep_commands(CLI::App& app);  // dst make, dst status    (cmd_sweep.cpp)
void register_bench_commands(CLI::App& app);  // dst bench               (cmd_bench.cpp)
void register_export_commands(CLI::App& app); // dst export              (cmd_export.cpp)
void register_plot_commands(CLI::App& app);   // dst plot                (cmd_plot.cpp)

// Set by a subcommand's callback; main returns it.
int& exit_code();
// argv as given, recorded in every output file.
std::vector<std::string>& command_line();

}  // namespace dst::app
