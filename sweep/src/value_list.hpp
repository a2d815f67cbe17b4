// Value lists of a family file: a scalar, a list, or a range
// {from, to, points, spacing: linear|log}, read into one axis of the product.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "dst/sweep/config_error.hpp"

namespace dst::sweep {

// One value list of the Cartesian product.
struct Axis {
  std::string name;                // "J", "fcl_gd", or a run key "system.seed"
  std::vector<YAML::Node> values;  // scalar nodes (generated ones carry no mark)
  SourceLocation location;         // the values.NAME key
};

// The most runs a family may expand to, and what to say to raise it.
struct RunLimit {
  std::size_t runs = 0;
  std::string how_to_raise;  // "raise max_runs or pass --force", ...
};

// Reads values.NAME (already checked against the family schema); range errors
// (from > to, log spacing from <= 0, several points between equal bounds, more
// points than limit.runs, checked before any is built) are ConfigErrors at the offending key.
Axis ReadAxis(const std::string& file, const std::string& name, const YAML::Node& node, SourceLocation where,
              const RunLimit& limit);

// Where a node sits in file (line and column from 1; 0, 0 for a generated node).
SourceLocation NodeLocation(const std::string& file, const YAML::Node& node);

// A generated number as a scalar node, rounded to 12 significant digits so a
// log range prints as 0.001, not 0.0010000000000000002.
YAML::Node NumberNode(double v);

}  // namespace dst::sweep
