#include "value_list.hpp"

#include <charconv>
#include <cmath>

#include <fmt/format.h>

#include "yaml_scalar.hpp"

namespace dst::sweep {

namespace {

// 12 significant digits keep the canonical text, and so the id, tidy.
double Tidy(double v) {
  std::string text = fmt::format("{:.12g}", v);
  double out = v;
  std::from_chars(text.data(), text.data() + text.size(), out);
  return out;
}

SourceLocation At(const std::string& file, const YAML::Node& node) { return NodeLocation(file, node); }

}  // namespace

SourceLocation NodeLocation(const std::string& file, const YAML::Node& node) {
  YAML::Mark m = node.Mark();
  if (m.is_null()) return {file, 0, 0};
  return {file, m.line + 1, m.column + 1};
}

YAML::Node NumberNode(double v) {
  char buffer[64];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, Tidy(v));
  return YAML::Node(std::string(buffer, end));
}

Axis ReadAxis(const std::string& file, const std::string& name, const YAML::Node& node, SourceLocation where,
              const RunLimit& limit) {
  Axis axis{name, {}, where};
  const std::string path = "values." + name;
  if (node.IsScalar()) {
    axis.values.push_back(node);
  } else if (node.IsSequence()) {
    for (const YAML::Node& item : node) axis.values.push_back(item);
  } else {
    const double from = ReadScalar(node["from"]).number;
    const double to = ReadScalar(node["to"]).number;
    const long points = static_cast<long>(*ReadInt64(node["points"]));
    const bool log_spacing = node["spacing"] && node["spacing"].Scalar() == "log";
    if (from > to) {
      throw ConfigError(At(file, node["from"]), path + ".from",
                        fmt::format("{} must not exceed to ({})", node["from"].Scalar(), node["to"].Scalar()));
    }
    if (log_spacing && from <= 0) {
      throw ConfigError(At(file, node["from"]), path + ".from",
                        fmt::format("{} must be > 0 for log spacing", node["from"].Scalar()));
    }
    if (points > 1 && from == to) {
      throw ConfigError(At(file, node["points"]), path + ".points",
                        fmt::format("{} points between equal bounds would all be the same run", points));
    }
    // Checked before a single value is built: a range of 1e12 points must not allocate.
    if (points > 0 && static_cast<unsigned long>(points) > limit.runs) {
      throw ConfigError(At(file, node["points"]), path + ".points",
                        fmt::format("{} points, more than the limit of {} runs ({})", points, limit.runs,
                                    limit.how_to_raise));
    }
    for (long i = 0; i < points; ++i) {
      double t = points == 1 ? 0.0 : double(i) / double(points - 1);
      double v = log_spacing ? std::exp(std::log(from) + t * (std::log(to) - std::log(from)))
                             : from + t * (to - from);
      if (i == points - 1 && points > 1) v = to;  // land exactly on the bound
      axis.values.push_back(NumberNode(v));
    }
  }
  return axis;
}

}  // namespace dst::sweep
