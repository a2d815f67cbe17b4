#include "run_filter.hpp"

#include <algorithm>
#include <cassert>
#include <set>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "dst/sweep/config_error.hpp"
#include "schema_validator.hpp"
#include "yaml_scalar.hpp"

namespace dst::sweep {

namespace {

constexpr const char* kOperatorChars = "=!<>";
constexpr const char* kOperatorList = "==, =, !=, <, <=, >, >=";

struct OperatorSpelling {
  const char* text;
  CompareOp op;
};
constexpr OperatorSpelling kOperators[] = {
    {"==", CompareOp::kEqual}, {"=", CompareOp::kEqual},      {"!=", CompareOp::kNotEqual},
    {"<", CompareOp::kLess},   {"<=", CompareOp::kLessEqual}, {">", CompareOp::kGreater},
    {">=", CompareOp::kGreaterEqual},
};

std::string Trimmed(const std::string& s) {
  const std::size_t first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

bool IsText(const RunKeyValue& v) { return std::holds_alternative<std::string>(v); }

// The keys nearest an unknown one: the closest spelling, and the keys of its
// section (or the sections, when that is unknown too).
std::string UnknownKeyMessage(const std::string& key) {
  const std::vector<std::string>& keys = RunKeyPaths();
  std::string message = "unknown key";
  if (auto near = ClosestMatch(key, keys)) message += fmt::format(" (did you mean '{}'?)", *near);
  const std::string section = key.substr(0, key.find('.'));
  std::vector<std::string> same_section;
  std::set<std::string> sections;
  for (const std::string& k : keys) {
    const std::string s = k.substr(0, k.find('.'));
    sections.insert(s);
    if (s == section) same_section.push_back(k);
  }
  if (!same_section.empty())
    return message + fmt::format("; the keys of {}: {}", section, fmt::join(same_section, ", "));
  return message + fmt::format("; keys are section.key as in run.yaml, the sections: {}", fmt::join(sections, ", "));
}

// VALUE for a number key: an integer exactly if it spells one (int64, else
// uint64), else a finite double.
RunKeyValue ReadNumberValue(const std::string& value, const std::string& key, const RunKeyValue& field,
                            const SourceLocation& where) {
  const YAML::Node node(value);
  const ScalarReading reading = ReadScalar(node);
  if (reading.kind == ScalarKind::kInteger) {
    if (auto i = ReadInt64(node)) return *i;
    if (auto u = ReadUInt64(node)) return *u;
  }
  if (reading.kind == ScalarKind::kInteger || reading.kind == ScalarKind::kNumber) return reading.number;
  const char* kind = std::holds_alternative<double>(field) ? "a real number" : "an integer";
  throw ConfigError(where, key,
                    fmt::format("'{}' is not a finite number ({} is {}; write e.g. {})", value, key, kind,
                                std::holds_alternative<double>(field) ? "1e-3" : "200"));
}

// A text key's VALUE, without one pair of quotes around it.
std::string Unquoted(const std::string& value) {
  if (value.size() >= 2 && (value.front() == '"' || value.front() == '\'') && value.back() == value.front())
    return value.substr(1, value.size() - 2);
  return value;
}

RunCondition ParseCondition(const std::string& text) {
  const SourceLocation where{fmt::format("--where '{}'", text), 0, 0};
  const std::size_t op_begin = text.find_first_of(kOperatorChars);
  const std::string key = Trimmed(text.substr(0, op_begin));
  if (op_begin == std::string::npos || key.empty()) {
    throw ConfigError(where, key, fmt::format("expected KEY OP VALUE with OP one of {}, e.g. 'control.J>=1e-3'",
                                              kOperatorList));
  }
  std::size_t op_end = text.find_first_not_of(kOperatorChars, op_begin);
  if (op_end == std::string::npos) op_end = text.size();
  const std::string op_text = text.substr(op_begin, op_end - op_begin);
  const std::string value = Trimmed(text.substr(op_end));
  const std::optional<RunKeyValue> field = RunKeyValueOf(dst::RunConfig{}, key);
  if (!field) throw ConfigError(where, key, UnknownKeyMessage(key));
  const auto* spelling = std::find_if(std::begin(kOperators), std::end(kOperators),
                                      [&](const OperatorSpelling& s) { return op_text == s.text; });
  if (spelling == std::end(kOperators)) {
    throw ConfigError(where, key, fmt::format("operator '{}' is not one of {}", op_text, kOperatorList));
  }
  if (value.empty()) throw ConfigError(where, key, fmt::format("no value after '{}'", op_text));
  RunCondition condition{text, key, spelling->op, {}};
  if (!IsText(*field)) {
    condition.value = ReadNumberValue(value, key, *field, where);
    return condition;
  }
  if (condition.op != CompareOp::kEqual && condition.op != CompareOp::kNotEqual) {
    throw ConfigError(where, key,
                      fmt::format("'{}' orders numbers, and {} is text (a keyword or a string): compare it "
                                  "with == or != only",
                                  op_text, key));
  }
  condition.value = Unquoted(value);
  CheckRunKeyword(key, std::get<std::string>(condition.value), where);
  return condition;
}

// -1, 0, 1: integers exactly, anything else as doubles (both are finite).
int CompareNumbers(const RunKeyValue& a, const RunKeyValue& b) {
  const auto as_double = [](const RunKeyValue& v) {
    return std::visit([](const auto& x) -> double {
      if constexpr (std::is_same_v<std::decay_t<decltype(x)>, std::string>) {
        return 0.0;  // not reached: text keys compare as text
      } else {
        return static_cast<double>(x);
      }
    }, v);
  };
  const bool integers = !std::holds_alternative<double>(a) && !std::holds_alternative<double>(b) && !IsText(a) &&
                        !IsText(b);
  if (integers) {
    return std::visit(
        [](const auto& x, const auto& y) -> int {
          using X = std::decay_t<decltype(x)>;
          using Y = std::decay_t<decltype(y)>;
          if constexpr (std::is_integral_v<X> && std::is_integral_v<Y>) {
            return std::cmp_less(x, y) ? -1 : std::cmp_equal(x, y) ? 0 : 1;
          } else {
            return 0;  // not reached: both are integers
          }
        },
        a, b);
  }
  const double x = as_double(a), y = as_double(b);
  return x < y ? -1 : x == y ? 0 : 1;
}

bool Holds(CompareOp op, int order) {
  switch (op) {
    case CompareOp::kEqual: return order == 0;
    case CompareOp::kNotEqual: return order != 0;
    case CompareOp::kLess: return order < 0;
    case CompareOp::kLessEqual: return order <= 0;
    case CompareOp::kGreater: return order > 0;
    case CompareOp::kGreaterEqual: return order >= 0;
  }
  return false;
}

bool ConditionHolds(const RunCondition& condition, const dst::RunConfig& config) {
  const std::optional<RunKeyValue> field = RunKeyValueOf(config, condition.key);
  assert(field && "Parse accepted only keys the config has");
  if (IsText(*field)) {
    return (std::get<std::string>(*field) == std::get<std::string>(condition.value)) ==
           (condition.op == CompareOp::kEqual);
  }
  return Holds(condition.op, CompareNumbers(*field, condition.value));
}

}  // namespace

RunFilter RunFilter::Parse(const std::vector<std::string>& texts) {
  RunFilter filter;
  for (const std::string& text : texts) filter.conditions_.push_back(ParseCondition(text));
  return filter;
}

bool RunFilter::Matches(const dst::RunConfig& config) const {
  return std::all_of(conditions_.begin(), conditions_.end(),
                     [&](const RunCondition& c) { return ConditionHolds(c, config); });
}

std::string RunFilter::Describe() const {
  std::vector<std::string> parts;
  for (const RunCondition& c : conditions_) parts.push_back(fmt::format("--where '{}'", c.text));
  return fmt::format("{}", fmt::join(parts, " "));
}

FilteredRuns SplitBySelection(std::vector<RunTask> to_run, const RunFilter& filter) {
  std::vector<bool> left_out(to_run.size(), false);
  std::set<std::string> left_out_ids;
  for (std::size_t i = 0; i < to_run.size(); ++i) {
    if (filter.Matches(to_run[i].run.resolved.config)) continue;
    left_out[i] = true;
    to_run[i].reason = "not selected by " + filter.Describe();
    left_out_ids.insert(to_run[i].run.id);
  }
  // A chain is in dependency order within a family, but a source may sit in
  // another family's list: repeat until nothing more is left out.
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < to_run.size(); ++i) {
      const std::string& source = to_run[i].run.warm_start_from_id;
      if (left_out[i] || source.empty() || !left_out_ids.count(source)) continue;
      left_out[i] = true;
      to_run[i].reason = fmt::format("its warm-start source {} is left out by {}", source, filter.Describe());
      left_out_ids.insert(to_run[i].run.id);
      changed = true;
    }
  }
  FilteredRuns out;
  for (std::size_t i = 0; i < to_run.size(); ++i)
    (left_out[i] ? out.left_out : out.selected).push_back(std::move(to_run[i]));
  return out;
}

}  // namespace dst::sweep
