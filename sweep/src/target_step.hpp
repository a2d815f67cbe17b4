// Non-family targets (fit, predict, figure): each runs one argv, and runs again
// only when its argv or the content of an input changed, or its output is gone.
// The evidence is a stamp file results/.stamps/<target>.json.
#pragma once

#include <string>
#include <vector>

#include "dst/sweep/workflow.hpp"

namespace dst::sweep {

struct TargetStaleness {
  bool stale = false;
  std::string reason;  // "no stamp", "input results/binary/table.csv changed", ...
};

std::vector<std::string> TargetArgv(const std::string& results_dir, const Workflow& workflow, const Target& target);

TargetStaleness TargetIsStale(const std::string& results_dir, const Workflow& workflow, const Target& target);

// Runs the target's argv (output to results/.logs/<target>.log); writes the stamp
// on success. Returns false with *why filled on failure.
bool BuildTarget(const std::string& results_dir, const Workflow& workflow, const Target& target, std::string* why);

}  // namespace dst::sweep
