#include "commands.hpp"
namespace dst::app {
void register_run_commands(CLI::App&) {}
}  // namespace dst::app
