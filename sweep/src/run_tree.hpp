// The engine of run-file loading, shared with family expansion: a run tree whose
// nodes may come from several places (a run file, --set overrides, a family file's
// base and values, generated values) is validated with each error attributed to
// where its key came from.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "dst/sweep/config_error.hpp"
#include "dst/sweep/run_file.hpp"

namespace dst::sweep {

struct RunTreeSource {
  std::string origin_file;  // names nodes that carry a yaml-cpp mark
  std::string base_dir;     // anchors a relative initial.from
  // Keys whose node came from elsewhere (an override, a generated value): errors
  // on them, or below them, point here instead of at the node's own mark.
  std::map<std::string, SourceLocation> key_origins;
};

ResolvedRun ResolveRunTree(const YAML::Node& node, const RunTreeSource& source);

// Where an error about key_path in a tree from source belongs.
SourceLocation LocateKey(const RunTreeSource& source, const std::string& key_path, const YAML::Mark& mark);

// The enum value of a run-file keyword (friction.model from kFrictionRules,
// control.mode and run.integrator from their ToString): a keyword the engine
// does not know is a ConfigError at where naming key_path, never a default.
// Defined for FrictionModel, ControlMode and Integrator.
template <class Enum>
Enum ParseEnumKeyword(const std::string& keyword, const SourceLocation& where, const std::string& key_path);
template <>
FrictionModel ParseEnumKeyword<FrictionModel>(const std::string&, const SourceLocation&, const std::string&);
template <>
ControlMode ParseEnumKeyword<ControlMode>(const std::string&, const SourceLocation&, const std::string&);
template <>
Integrator ParseEnumKeyword<Integrator>(const std::string&, const SourceLocation&, const std::string&);

// Every "section.key" of the run schema, sorted.
const std::vector<std::string>& RunKeyPaths();

// One key of a resolved config as `dst make --where` compares it (run_filter.hpp):
// integer keys exactly, real keys as the double itself, every other key (enum
// keywords, booleans, strings) as its canonical YAML text, a string unquoted.
using RunKeyValue = std::variant<std::int64_t, std::uint64_t, double, std::string>;
// nullopt: the run config has no key key_path.
std::optional<RunKeyValue> RunKeyValueOf(const dst::RunConfig& config, std::string_view key_path);
// A ConfigError at where naming key_path and the engine's keywords if key_path is
// an enum key and keyword is not one of them; nothing for other keys.
void CheckRunKeyword(std::string_view key_path, const std::string& keyword, const SourceLocation& where);

// Sets root[section][key] = value for a dotted "section.key" path.
void SetRunKey(YAML::Node& root, const std::string& key_path, const YAML::Node& value);

// Parses YAML text, turning syntax errors into ConfigError "file:L:C: yaml: ...".
YAML::Node ParseYamlText(const std::string& text, const std::string& origin_file);
// Reads and parses a file; a missing or unreadable file is a ConfigError too.
YAML::Node ParseYamlFile(const std::string& path);

}  // namespace dst::sweep
