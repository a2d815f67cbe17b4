// Placeholder until the fit commands land.
#include "commands.hpp"
namespace dst::app {
void register_fit_commands(CLI::App&) {}
}  // namespace dst::app
