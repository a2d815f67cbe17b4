// Placeholder until the sweep commands land.
#include "commands.hpp"
namespace dst::app {
void register_sweep_commands(CLI::App&) {}
}  // namespace dst::app
