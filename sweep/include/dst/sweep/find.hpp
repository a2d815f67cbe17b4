// `dst find KEY=VALUE...`: the runs whose configuration matches a partial state
// point (signac's `find`), in a workflow or over a results folder.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "dst/sweep/make.hpp"

namespace dst::sweep {

// section.key -> the value as the run loader reads it (a YAML scalar).
using FindQuery = std::vector<std::pair<std::string, YAML::Node>>;

// Parses "control.J=1e-3" terms; an unknown key or a term without '=' is a
// ConfigError at "find:<term number>:<column>".
FindQuery ParseFindQuery(const std::vector<std::string>& terms);

// Whether every term holds in a canonical run YAML: numbers compare as the
// doubles the loader reads (1e-3 equals 0.001), other scalars as their kind and text.
bool MatchesQuery(const std::string& run_yaml, const FindQuery& query);

// Prints "ID STATE FOLDER FAMILIES LABEL" per match. With a workflow: its planned
// runs (every target's, done or not); with workflow_path empty: every run folder
// under the results folder (its record.json, else its run.yaml). Exit codes: 0
// some run matched, 1 none did, 2 bad query or workflow.
int Find(const std::string& workflow_path, const std::vector<std::string>& terms, const MakeOptions& options);

}  // namespace dst::sweep
