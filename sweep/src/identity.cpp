#include "identity.hpp"

#include <cassert>
#include <climits>
#include <filesystem>
#include <regex>

#include <fmt/format.h>

#include "dst/sweep/run_file.hpp"

namespace dst::sweep {

namespace {

std::string IdentityTextOf(const std::string& canonical_yaml, const std::string& warm_start_from_id) {
  std::string text = canonical_yaml + "physics_version=" + std::to_string(dst::kPhysicsVersion);
  if (!warm_start_from_id.empty()) text += "\nwarm_start_from=" + warm_start_from_id;
  return text;
}

std::string IdOf(const std::string& identity_text) {
  return Sha256Hex(identity_text).substr(0, kRunIdHexDigits);
}

}  // namespace

std::string RunIdentityText(const RunConfig& config, const std::string& warm_start_from_id) {
  return IdentityTextOf(CanonicalYaml(config), warm_start_from_id);
}

std::string RunId(const RunConfig& config, const std::string& warm_start_from_id) {
  return IdOf(RunIdentityText(config, warm_start_from_id));
}

std::string RunId(const ResolvedRun& resolved, const std::string& warm_start_from_id) {
  assert(resolved.resolved_yaml == CanonicalYaml(resolved.config));
  return IdOf(IdentityTextOf(resolved.resolved_yaml, warm_start_from_id));
}

bool IsSafeName(const std::string& name) {
  static const std::regex kSafe("[A-Za-z0-9_][A-Za-z0-9_.-]*");
  return std::regex_match(name, kSafe) && name.find("..") == std::string::npos;
}

namespace {

// WriteFileAtomically (files.cpp) writes path + ".tmp." + pid first; a pid has at
// most 7 digits (Linux's pid_max is at most 2^22).
constexpr std::size_t kTemporarySuffix = 5 + 7;

std::string Abbreviated(const std::string& text) {
  return text.size() <= 40 ? text : fmt::format("{}...{}", text.substr(0, 20), text.substr(text.size() - 12));
}

}  // namespace

std::optional<std::string> ResultsPathProblem(const std::string& relative, const std::string& results_dir) {
  namespace fs = std::filesystem;
  const fs::path path(relative);
  for (auto part = path.begin(); part != path.end(); ++part) {
    const bool last = std::next(part) == path.end();
    const std::size_t length = part->string().size() + (last ? kTemporarySuffix : 0);
    if (length > NAME_MAX) {
      return fmt::format("makes the results path component '{}' {} characters long{}, beyond the {} a file name "
                         "may have (NAME_MAX): shorten the name",
                         Abbreviated(part->string()), part->string().size(),
                         last ? fmt::format(" ({} with the writer's .tmp.<pid> suffix)", length) : "", NAME_MAX);
    }
  }
  std::error_code ec;
  fs::path results = fs::absolute(results_dir, ec);
  if (ec) results = results_dir;
  const std::size_t full = (results / path).string().size() + kTemporarySuffix;
  if (full >= PATH_MAX) {
    return fmt::format("makes the results path '{}' {} characters long (with the writer's suffix), beyond the {} a "
                       "path may have (PATH_MAX): shorten it",
                       Abbreviated((results / path).string()), full, PATH_MAX);
  }
  return std::nullopt;
}

}  // namespace dst::sweep
