// `dst make --where 'KEY OP VALUE'`: which planned runs may start, by the values of
// their resolved config. KEY is a key of the canonical run YAML (run.yaml), OP one
// of == (or =), !=, <, <=, >, >=. Number keys compare as numbers (1e-3 equals
// 0.001; integer keys exactly when VALUE is an integer), every other key (enum
// keywords, strings) by its canonical text, with == and != only.
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "dst/engine/config.hpp"
#include "dst/sweep/executor.hpp"
#include "run_tree.hpp"

namespace dst::sweep {

enum class CompareOp { kEqual, kNotEqual, kLess, kLessEqual, kGreater, kGreaterEqual };

// One parsed --where condition.
struct RunCondition {
  std::string text;  // as given, for messages
  std::string key;   // "control.J"
  CompareOp op = CompareOp::kEqual;
  RunKeyValue value;  // the VALUE read as the key's kind (an integer key's VALUE may be a double)
};

class RunFilter {
 public:
  RunFilter() = default;  // selects every run
  // Parses each --where text. Throws ConfigError at "--where 'TEXT'" naming the
  // key, the value and the constraint: an unknown key (with the closest keys),
  // a bad operator, an ordering operator on a text key, a VALUE that is not a
  // number for a number key, a keyword the engine does not know for an enum key.
  static RunFilter Parse(const std::vector<std::string>& texts);

  bool empty() const { return conditions_.empty(); }
  const std::vector<RunCondition>& conditions() const { return conditions_; }
  // Whether every condition holds for config.
  bool Matches(const dst::RunConfig& config) const;
  // "--where 'control.J>=1e-3' --where 'system.seed==1'" for progress lines.
  std::string Describe() const;

 private:
  std::vector<RunCondition> conditions_;
};

// The runs a make would start, split by the filter: a selected run whose
// warm-start source is left out is left out too (it needs the source's run.h5 or
// end_state.h5). Each left-out task's reason says why.
struct FilteredRuns {
  std::vector<RunTask> selected;
  std::vector<RunTask> left_out;
};
FilteredRuns SplitBySelection(std::vector<RunTask> to_run, const RunFilter& filter);

}  // namespace dst::sweep
