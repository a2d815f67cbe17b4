#include "dst/sweep/check.hpp"

#include "dst/sweep/family.hpp"
#include "dst/sweep/run_file.hpp"
#include "run_tree.hpp"
#include "dst/sweep/workflow.hpp"

namespace dst::sweep {

CheckOutcome CheckFile(const std::string& path) {
  CheckOutcome outcome;
  try {
    YAML::Node root = ParseYamlFile(path);
    // The top-level key tells the kind: family files name their family,
    // workflows their workflow; anything else is a run file.
    if (root.IsMap() && root["family"]) {
      outcome.kind = "family";
      Family family = LoadFamilyFile(path);
      outcome.kind = "family, " + std::to_string(family.runs.size()) + " runs";
    } else if (root.IsMap() && root["workflow"]) {
      outcome.kind = "workflow";
      Workflow workflow = LoadWorkflow(path);
      outcome.kind = "workflow, " + std::to_string(workflow.targets.size()) + " targets";
    } else {
      outcome.kind = "run";
      LoadRunFile(path);
    }
    outcome.ok = true;
  } catch (const ConfigError& e) {
    outcome.error = e.what();
  }
  return outcome;
}

}  // namespace dst::sweep
