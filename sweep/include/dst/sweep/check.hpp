// `dst check`: tells what kind of YAML file this is and whether it is valid.
#pragma once

#include <string>

namespace dst::sweep {

struct CheckOutcome {
  bool ok = false;
  std::string kind;   // "run", "family" or "workflow"
  std::string error;  // the ConfigError text, "file:line:col: key: message"
};

CheckOutcome CheckFile(const std::string& path);

}  // namespace dst::sweep
