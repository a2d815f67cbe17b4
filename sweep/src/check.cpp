#include "dst/sweep/check.hpp"

#include "dst/sweep/run_file.hpp"
#include "dst/sweep/run_tree.hpp"

namespace dst::sweep {

CheckOutcome CheckFile(const std::string& path) {
  CheckOutcome outcome;
  try {
    YAML::Node root = ParseYamlFile(path);
    outcome.kind = "run";
    LoadRunFile(path);
    outcome.ok = true;
  } catch (const ConfigError& e) {
    outcome.error = e.what();
  }
  return outcome;
}

}  // namespace dst::sweep
