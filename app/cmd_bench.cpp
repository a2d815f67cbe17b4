// Placeholder until the bench commands land.
#include "commands.hpp"
namespace dst::app {
void register_bench_commands(CLI::App&) {}
}  // namespace dst::app
