#include "yaml_scalar.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <regex>

namespace dst::sweep {

namespace {

// A string whatever it spells (docs/workflows.md: numbers must be plain): yaml-cpp
// tags plain scalars "?", quoted (non-plain) ones "!", and keeps an explicit tag
// as written, so `!!str 0.01` (YAML's core string tag, also spelled in full) is a
// string, as YAML says, never the number 0.01.
bool IsString(const YAML::Node& node) {
  return node.Tag() == "!" || node.Tag() == "tag:yaml.org,2002:str" || node.Tag() == "!!str";
}

std::string Lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool ParseDouble(const std::string& text, double* out) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+'
  auto [ptr, ec] = std::from_chars(first, last, *out);
  if (ec == std::errc::result_out_of_range) {
    *out = HUGE_VAL;  // underflow also lands here; treat tiny magnitudes as 0 below
    return true;
  }
  return ec == std::errc() && ptr == last;
}

}  // namespace

ScalarReading ReadScalar(const YAML::Node& node) {
  ScalarReading r;
  if (!node.IsDefined() || node.IsNull()) {
    r.kind = ScalarKind::kNull;
    return r;
  }
  if (!node.IsScalar() || IsString(node)) return r;
  const std::string& text = node.Scalar();
  static const std::regex kInteger("[-+]?[0-9]+");
  static const std::regex kFloat("[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?");
  static const std::regex kNonFinite("[-+]?(\\.inf|inf|infinity|\\.nan|nan)");
  const std::string lower = Lowercase(text);
  if (lower == "null" || lower == "~" || text.empty()) {
    r.kind = ScalarKind::kNull;
  } else if (lower == "true" || lower == "false") {
    r.kind = ScalarKind::kBoolean;
    r.boolean = lower == "true";
  } else if (std::regex_match(lower, kNonFinite)) {
    r.kind = ScalarKind::kNonFinite;
  } else if (std::regex_match(text, kInteger) || std::regex_match(text, kFloat)) {
    double value = 0;
    ParseDouble(text, &value);
    if (!std::isfinite(value)) {
      // from_chars reports underflow as out of range too; decide by the exponent sign.
      bool underflow = lower.find("e-") != std::string::npos;
      if (!underflow) {
        r.kind = ScalarKind::kNonFinite;
        return r;
      }
      value = 0.0;
    }
    r.kind = std::regex_match(text, kInteger) ? ScalarKind::kInteger : ScalarKind::kNumber;
    r.number = value;
  }
  return r;
}

std::string DescribeNodeKind(const YAML::Node& node) {
  if (!node.IsDefined()) return "nothing";
  switch (node.Type()) {
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined: return "null";
    case YAML::NodeType::Scalar: break;
  }
  switch (ReadScalar(node).kind) {
    case ScalarKind::kNull: return "null";
    case ScalarKind::kBoolean: return "boolean";
    case ScalarKind::kInteger: return "integer";
    case ScalarKind::kNumber: return "number";
    case ScalarKind::kNonFinite: return "non-finite number";
    case ScalarKind::kString: return "string";
  }
  return "?";
}

std::optional<std::int64_t> ReadInt64(const YAML::Node& node) {
  ScalarReading r = ReadScalar(node);
  if (r.kind == ScalarKind::kInteger) {
    std::string text = node.Scalar();
    const char* first = text.data();
    if (*first == '+') ++first;
    std::int64_t v = 0;
    auto [ptr, ec] = std::from_chars(first, text.data() + text.size(), v);
    if (ec == std::errc() && ptr == text.data() + text.size()) return v;
    return std::nullopt;
  }
  if (r.kind == ScalarKind::kNumber && std::floor(r.number) == r.number &&
      std::fabs(r.number) < 9.0e15) {
    return static_cast<std::int64_t>(r.number);
  }
  return std::nullopt;
}

std::optional<std::uint64_t> ReadUInt64(const YAML::Node& node) {
  ScalarReading r = ReadScalar(node);
  if (r.kind == ScalarKind::kInteger) {
    std::string text = node.Scalar();
    const char* first = text.data();
    if (*first == '+') ++first;
    std::uint64_t v = 0;
    auto [ptr, ec] = std::from_chars(first, text.data() + text.size(), v);
    if (ec == std::errc() && ptr == text.data() + text.size()) return v;
    return std::nullopt;
  }
  if (r.kind == ScalarKind::kNumber && r.number >= 0 && std::floor(r.number) == r.number &&
      r.number < 9.0e15) {
    return static_cast<std::uint64_t>(r.number);
  }
  return std::nullopt;
}

}  // namespace dst::sweep
