#include "family_points.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "identity.hpp"
#include "schema_validator.hpp"
#include "yaml_scalar.hpp"

namespace dst::sweep {

namespace {

// Two value nodes that set the same value: numbers by value, other scalars by text.
bool SameValue(const YAML::Node& a, const YAML::Node& b) {
  const ScalarReading x = ReadScalar(a), y = ReadScalar(b);
  const auto numeric = [](ScalarKind k) { return k == ScalarKind::kInteger || k == ScalarKind::kNumber; };
  if (numeric(x.kind) && numeric(y.kind)) return x.number == y.number;
  return a.Scalar() == b.Scalar();
}

}  // namespace

std::vector<ExtraPoint> ReadExtraPoints(const std::string& file, const YAML::Node& points,
                                        const std::vector<Axis>& axes) {
  std::vector<std::string> names;
  for (const Axis& axis : axes) names.push_back(axis.name);
  const std::string rule = fmt::format("a point names exactly the keys of values ({})", fmt::join(names, ", "));
  std::vector<ExtraPoint> out;
  out.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const YAML::Node entry = points[i];
    ExtraPoint point{{}, NodeLocation(file, entry), fmt::format("points[{}]", i)};
    for (auto it = entry.begin(); it != entry.end(); ++it) {
      const std::string name = it->first.Scalar();
      if (std::find(names.begin(), names.end(), name) == names.end()) {
        std::string message = "not one of this family's values: " + rule;
        if (auto near = ClosestMatch(name, names)) message += fmt::format(" (did you mean '{}'?)", *near);
        throw ConfigError(NodeLocation(file, it->first), point.key + "." + name, message);
      }
      point.values.emplace(name, it->second);
    }
    for (const std::string& name : names) {
      if (!point.values.count(name)) throw ConfigError(point.origin, point.key + "." + name, "missing: " + rule);
    }
    out.push_back(std::move(point));
  }
  return out;
}

bool IsJAxis(const std::string& name) { return name == "J" || name == "control.J"; }

std::string ChainKeyOf(const ExtraPoint& point, const std::vector<Axis>& axes) {
  std::string key;
  for (const Axis& axis : axes) {
    if (IsJAxis(axis.name)) continue;
    const YAML::Node& v = point.values.at(axis.name);
    auto same = std::find_if(axis.values.begin(), axis.values.end(), [&](const YAML::Node& a) { return SameValue(a, v); });
    key += fmt::format("{}={}\n", axis.name, same != axis.values.end() ? same->Scalar() : v.Scalar());
  }
  return key;
}

void RefuseRepeatedPoints(const std::vector<PlannedRun>& runs) {
  std::map<std::string, const PlannedRun*> seen;  // configuration id -> its first run
  for (const PlannedRun& run : runs) {
    auto [it, inserted] = seen.emplace(RunId(run.resolved), &run);
    if (inserted || run.origin_key == "values") continue;
    const PlannedRun& first = *it->second;
    throw ConfigError(run.origin, run.origin_key,
                      fmt::format("'{}' ({}) and '{}' ({}) expand to the same run; remove the {}", first.label,
                                  first.origin_key, run.label, run.origin_key,
                                  first.origin_key == "values" ? "point" : "duplicate point"));
  }
}

}  // namespace dst::sweep
