// Run identity: what makes two runs "the same run" for the cache.
#pragma once

#include <optional>
#include <string>

#include "dst/engine/config.hpp"

namespace dst::sweep {

struct ResolvedRun;

inline constexpr int kRunIdHexDigits = 16;

// First 16 hex digits of Sha256Hex(CanonicalYaml(config) + "physics_version=" +
// kPhysicsVersion). A warm-started run also depends on the state it starts from,
// so its text gets "\nwarm_start_from=<neighbour id>" appended: results never
// depend on execution order without the id saying so. config.initial.from of a
// warm-started run must be empty here (the path is filled in only at execution).
std::string RunIdentityText(const dst::RunConfig& config, const std::string& warm_start_from_id = "");
std::string RunId(const dst::RunConfig& config, const std::string& warm_start_from_id = "");
// The same id from a resolved run's canonical text (resolved_yaml, which must be
// CanonicalYaml(config)), without writing the canonical form a second time.
std::string RunId(const ResolvedRun& resolved, const std::string& warm_start_from_id = "");

// Family, target and file names that may become paths below results/.
bool IsSafeName(const std::string& name);

// Whether the OS can create a product at `relative` (below the results folder):
// every component, the last with WriteFileAtomically's ".tmp.<pid>" suffix, at
// most NAME_MAX, and the whole path below results_dir (loading checks the default,
// results/ in the current folder; dst make checks its --results) shorter than PATH_MAX. The problem, or nothing; callers
// throw it as a ConfigError at the key that made the name, before anything runs.
std::optional<std::string> ResultsPathProblem(const std::string& relative, const std::string& results_dir = "results");

}  // namespace dst::sweep
