// `dst clean --superseded`: run folders that no workflow refers to any more
// (a value or the physics version changed), listed or removed.
#pragma once

#include <string>
#include <vector>

#include "dst/sweep/family.hpp"

namespace dst::sweep {

struct CleanOptions {
  // --results: the one folder to clean. Empty: every folder the workflows declare
  // (`results: DIR`), results/ for a workflow that declares none, as `dst make` picks.
  std::string results_dir;
  // The workflows whose runs are kept; empty: every *.yaml under workflows/.
  std::vector<std::string> workflows;
  bool dry_run = false;            // -n: list, remove nothing
  bool include_committed = false;  // also folders holding git-tracked files (their records)
  ExpansionLimits limits;
};

// Exit codes: 0 listed or removed, 1 a removal failed, 2 a workflow did not load
// (nothing removed: a run of an unreadable workflow would look superseded).
int CleanSuperseded(const CleanOptions& options);

}  // namespace dst::sweep
