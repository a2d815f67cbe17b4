// Extra points of a family file: `points:`, runs beyond the product of `values:`
// (docs/workflows.md, "Extra points"), e.g. the seed replicas a replica plan picks.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "dst/sweep/config_error.hpp"
#include "dst/sweep/family.hpp"
#include "value_list.hpp"

namespace dst::sweep {

// One entry of points: a value node (with its mark) for every axis of values.
struct ExtraPoint {
  std::map<std::string, YAML::Node> values;  // by axis name
  SourceLocation origin;                     // the entry
  std::string key;                           // "points[i]"
};

// Reads points (already checked against the family schema). Each entry names
// exactly the axes of values: a missing or an extra key is a ConfigError at the
// entry (missing) or the key (extra), naming points[i].KEY and the rule. The values
// themselves are checked when the run is resolved, as every value of the product.
std::vector<ExtraPoint> ReadExtraPoints(const std::string& file, const YAML::Node& points,
                                        const std::vector<Axis>& axes);

// The J axis, which warm-start chains run along.
bool IsJAxis(const std::string& name);

// The warm-start chain key of a point: that of the product runs with its values
// other than J ("name=value\n" per axis, each value spelt as the axis spells it
// when equal to one of the axis's values: 0.70 joins the chain of 0.7).
std::string ChainKeyOf(const ExtraPoint& point, const std::vector<Axis>& axes);

// A point whose configuration is a product run's or an earlier point's is a
// ConfigError at the point naming both labels. Compared by configuration, not by
// id: in a warm-start chain a repeated run would get another id (it would start
// from its twin). Repeats within the product are AssignIdentities' to report.
void RefuseRepeatedPoints(const std::vector<PlannedRun>& runs);

}  // namespace dst::sweep
