// `dst make --explain` for a run that is new: what changed against the stored
// record it replaces (same family, no longer used by any run of the workflow).
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "dst/sweep/executor.hpp"

namespace dst::sweep {

// "section.key" -> value text of a canonical run YAML (CanonicalYaml's layout).
std::map<std::string, std::string> FlattenCanonicalYaml(const std::string& yaml);

// "control.J: 0.03 → 0.05, run.strain: 3 → 4" between two canonical YAMLs.
std::string DescribeConfigChange(const std::string& old_yaml, const std::string& new_yaml);

// For each task whose run has never run: "differs from the stored record <id>:
// <changes>" against the record of one of its families that no id in current_ids
// uses and that differs in the fewest keys; tasks with no such record are absent.
std::map<std::string, std::string> ExplainNewRuns(const std::string& results_dir,
                                                  const std::set<std::string>& current_ids,
                                                  const std::vector<RunTask>& new_runs);

}  // namespace dst::sweep
