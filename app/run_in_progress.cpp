#include "run_in_progress.hpp"

#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "dst/engine/simulation.hpp"
#include "dst/sweep/run_file.hpp"

namespace dst::app {

RunArchive ReadRunWithSummary(const std::string& path, bool* in_progress) {
  RunArchive run = ReadRunArchive(path);
  if (in_progress) *in_progress = !run.has_summary;
  if (run.has_summary) return run;
  // The checkpoint carries the run's resolved YAML (/parameters): its run settings
  // (run.transient, run.strain, run.max_time) decide what the summary averages.
  YAML::Node node;
  try {
    node = YAML::Load(run.provenance.resolved_yaml);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": its resolved configuration does not parse: " + e.what());
  }
  const sweep::ResolvedRun resolved = sweep::ResolveRunNode(node, path + " (/parameters/resolved_yaml)");
  run.summary = SummaryIfEndedNow(run, resolved.config);
  run.has_summary = true;
  return run;
}

}  // namespace dst::app
