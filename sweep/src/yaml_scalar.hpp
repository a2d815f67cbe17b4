// How a YAML scalar reads as a JSON-Schema type. yaml-cpp keeps every scalar as
// text; this applies the YAML 1.2 core schema (plus a few spellings of NaN and
// infinity that users write) so the validator and the loaders agree.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <yaml-cpp/yaml.h>

namespace dst::sweep {

enum class ScalarKind {
  kNull,       // ~, null, or nothing
  kBoolean,    // true / false
  kInteger,    // [-+]?[0-9]+
  kNumber,     // a finite float
  kNonFinite,  // .inf, -.inf, .nan, nan, inf, or a float that overflows
  kString,     // anything else, and every quoted scalar
};

struct ScalarReading {
  ScalarKind kind = ScalarKind::kString;
  double number = 0.0;  // kInteger and kNumber
  bool boolean = false;
};

ScalarReading ReadScalar(const YAML::Node& node);

// A word for error messages: "integer", "a mapping", "null", ...
std::string DescribeNodeKind(const YAML::Node& node);

// Exact integer readings (the double in ScalarReading loses precision above 2^53).
std::optional<std::int64_t> ReadInt64(const YAML::Node& node);
std::optional<std::uint64_t> ReadUInt64(const YAML::Node& node);

}  // namespace dst::sweep
