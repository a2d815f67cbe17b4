#include "identity.hpp"

#include <regex>

#include "dst/sweep/run_file.hpp"

namespace dst::sweep {

std::string RunIdentityText(const RunConfig& config, const std::string& warm_start_from_id) {
  std::string text = CanonicalYaml(config) + "physics_version=" + std::to_string(dst::kPhysicsVersion);
  if (!warm_start_from_id.empty()) text += "\nwarm_start_from=" + warm_start_from_id;
  return text;
}

std::string RunId(const RunConfig& config, const std::string& warm_start_from_id) {
  return Sha256Hex(RunIdentityText(config, warm_start_from_id)).substr(0, kRunIdHexDigits);
}

bool IsSafeName(const std::string& name) {
  static const std::regex kSafe("[A-Za-z0-9_][A-Za-z0-9_.-]*");
  return std::regex_match(name, kSafe) && name.find("..") == std::string::npos;
}

}  // namespace dst::sweep
