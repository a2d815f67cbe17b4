#include "yaml_scalar.hpp"

#include <charconv>
#include <cmath>
#include <string_view>

namespace dst::sweep {

namespace {

// A string whatever it spells (docs/workflows.md: numbers must be plain): yaml-cpp
// tags plain scalars "?", quoted (non-plain) ones "!", and keeps an explicit tag
// as written, so `!!str 0.01` (YAML's core string tag, also spelled in full) is a
// string, as YAML says, never the number 0.01.
bool IsString(const YAML::Node& node) {
  const std::string& tag = node.Tag();
  return tag == "!" || tag == "tag:yaml.org,2002:str" || tag == "!!str";
}

// ASCII only, as std::tolower in the "C" locale dst runs in.
bool EqualsIgnoringCase(std::string_view text, std::string_view lowercase_word) {
  if (text.size() != lowercase_word.size()) return false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i] >= 'A' && text[i] <= 'Z' ? static_cast<char>(text[i] - 'A' + 'a') : text[i];
    if (c != lowercase_word[i]) return false;
  }
  return true;
}

bool IsSign(char c) { return c == '+' || c == '-'; }
bool IsDigit(char c) { return c >= '0' && c <= '9'; }

std::size_t SkipDigits(std::string_view s, std::size_t i) {
  while (i < s.size() && IsDigit(s[i])) ++i;
  return i;
}

std::string_view WithoutSign(std::string_view s) {
  return !s.empty() && IsSign(s.front()) ? s.substr(1) : s;
}

// The core schema's number spellings, matched by hand (std::regex_match cost a
// sixth of planning a family; yaml_scalar_test checks this against the
// expressions):
//   kInteger  [-+]?[0-9]+
//   kFloat    [-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?   (and not an integer)
// Anything else (hex, padding, '_', a lone '.') is kNeither.
enum class NumberShape { kNeither, kInteger, kFloat };

NumberShape ShapeOf(std::string_view text) {
  const std::string_view s = WithoutSign(text);
  const std::size_t whole_end = SkipDigits(s, 0);
  const bool has_whole = whole_end > 0;
  if (has_whole && whole_end == s.size()) return NumberShape::kInteger;
  std::size_t i = whole_end;
  if (i < s.size() && s[i] == '.') {
    const std::size_t fraction_end = SkipDigits(s, i + 1);
    if (!has_whole && fraction_end == i + 1) return NumberShape::kNeither;  // '.' needs a digit beside it
    i = fraction_end;
  } else if (!has_whole) {
    return NumberShape::kNeither;
  }
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    std::size_t exponent = i + 1;
    if (exponent < s.size() && IsSign(s[exponent])) ++exponent;
    const std::size_t exponent_end = SkipDigits(s, exponent);
    if (exponent_end == exponent) return NumberShape::kNeither;
    i = exponent_end;
  }
  return i == s.size() ? NumberShape::kFloat : NumberShape::kNeither;
}

// [-+]?(\.inf|inf|infinity|\.nan|nan), in any case.
bool IsNonFiniteWord(std::string_view text) {
  const std::string_view word = WithoutSign(text);
  for (std::string_view w : {".inf", "inf", "infinity", ".nan", "nan"}) {
    if (EqualsIgnoringCase(word, w)) return true;
  }
  return false;
}

bool HasNegativeExponent(std::string_view text) {
  for (std::size_t i = 0; i + 1 < text.size(); ++i) {
    if ((text[i] == 'e' || text[i] == 'E') && text[i + 1] == '-') return true;
  }
  return false;
}

bool ParseDouble(std::string_view text, double* out) {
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

// The exact integer text spells, if it is an integer of type Int.
template <class Int>
std::optional<Int> ParseInteger(const std::string& text) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (*first == '+') ++first;
  Int v = 0;
  auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec == std::errc() && ptr == last) return v;
  return std::nullopt;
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
  if (text.empty() || text == "~" || EqualsIgnoringCase(text, "null")) {
    r.kind = ScalarKind::kNull;
    return r;
  }
  if (EqualsIgnoringCase(text, "true") || EqualsIgnoringCase(text, "false")) {
    r.kind = ScalarKind::kBoolean;
    r.boolean = EqualsIgnoringCase(text, "true");
    return r;
  }
  if (IsNonFiniteWord(text)) {
    r.kind = ScalarKind::kNonFinite;
    return r;
  }
  const NumberShape shape = ShapeOf(text);
  if (shape == NumberShape::kNeither) return r;
  double value = 0;
  ParseDouble(text, &value);
  if (!std::isfinite(value)) {
    // from_chars reports underflow as out of range too; decide by the exponent sign.
    if (!HasNegativeExponent(text)) {
      r.kind = ScalarKind::kNonFinite;
      return r;
    }
    value = 0.0;
  }
  r.kind = shape == NumberShape::kInteger ? ScalarKind::kInteger : ScalarKind::kNumber;
  r.number = value;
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
  if (r.kind == ScalarKind::kInteger) return ParseInteger<std::int64_t>(node.Scalar());
  if (r.kind == ScalarKind::kNumber && std::floor(r.number) == r.number &&
      std::fabs(r.number) < 9.0e15) {
    return static_cast<std::int64_t>(r.number);
  }
  return std::nullopt;
}

std::optional<std::uint64_t> ReadUInt64(const YAML::Node& node) {
  ScalarReading r = ReadScalar(node);
  if (r.kind == ScalarKind::kInteger) return ParseInteger<std::uint64_t>(node.Scalar());
  if (r.kind == ScalarKind::kNumber && r.number >= 0 && std::floor(r.number) == r.number &&
      r.number < 9.0e15) {
    return static_cast<std::uint64_t>(r.number);
  }
  return std::nullopt;
}

}  // namespace dst::sweep
