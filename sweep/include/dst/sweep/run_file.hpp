// Run files: YAML -> schema validation (schemas/run.schema.json, compiled in) ->
// dst::RunConfig -> RunConfig::IsValid, every error naming file:line:col and key.
#pragma once

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "dst/engine/config.hpp"
#include "dst/sweep/config_error.hpp"
#include "dst/sweep/sha256.hpp"

namespace dst::sweep {

struct ResolvedRun {
  dst::RunConfig config;
  std::string resolved_yaml;  // CanonicalYaml(config)
  // Sha256Hex(resolved_yaml), which dst run records: computed when asked, not for
  // every run a family plans (one SHA-256 per run was ~6 % of planning).
  std::string config_hash() const { return Sha256Hex(resolved_yaml); }
};

// Loads, applies `--set section.key=value` overrides (each parsed as a YAML
// scalar; an unknown key is an error naming "--set"), validates, maps to RunConfig.
// Throws ConfigError.
ResolvedRun LoadRunFile(const std::string& path, const std::vector<std::string>& set_overrides = {});

// Validates an already parsed run tree; origin_file names it in errors, and its
// folder anchors a relative initial.from. Throws ConfigError.
ResolvedRun ResolveRunNode(const YAML::Node& node, const std::string& origin_file);

// Every key including defaults, sections and keys sorted, doubles printed as the
// shortest text that round-trips (std::to_chars): the same config always gives
// the same bytes, and so the same hash.
std::string CanonicalYaml(const dst::RunConfig& config);

}  // namespace dst::sweep
