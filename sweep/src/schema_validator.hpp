// A validator for the JSON-Schema (draft-07) subset our schemas use, walking a
// yaml-cpp tree so every finding keeps the line and column of the offending node.
// Supported: type (object, number, integer, string, boolean, array, or a list of
// them), properties, additionalProperties (false or a schema), required, enum,
// minimum, maximum, exclusiveMinimum, exclusiveMaximum, minItems, maxItems, items,
// anyOf, oneOf (treated as anyOf), $ref ("#/definitions/X" or "FILE.schema.json"
// among the embedded schemas, optionally with "#/..."), pattern, minLength.
// "default", "description", "title" are annotations only.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

namespace dst::sweep {

struct SchemaFinding {
  std::string key_path;  // dotted, e.g. "friction.fcl" or "values.J[2]"
  YAML::Mark mark;       // 0-based, from yaml-cpp
  std::string message;   // e.g. "expected integer, got 'abc'"
};

// The parsed embedded schema of that name (e.g. "run.schema.json"); throws
// std::logic_error if the build embedded no such schema.
const nlohmann::json& EmbeddedSchemaJson(const std::string& name);

// Returns the first violation, or nothing when the node conforms. key_prefix is
// prepended to every reported path (validating a sub-tree of a larger file).
std::optional<SchemaFinding> ValidateAgainstSchema(const YAML::Node& node,
                                                   const std::string& schema_name,
                                                   const std::string& key_prefix = "");

// The closest of candidates to word by edit distance, if close enough to be a typo.
std::optional<std::string> ClosestMatch(const std::string& word,
                                        const std::vector<std::string>& candidates);

// The sub-schema describing a dotted key path ("friction.fcl") in schema_name, or
// nullptr if the schema allows no such key.
const nlohmann::json* SchemaForKeyPath(const std::string& schema_name, const std::string& key_path);

}  // namespace dst::sweep
