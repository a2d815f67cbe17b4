// Workflow files (schemas/workflow.schema.json): named targets — families, fits,
// predictions, figures — and what each depends on. A family file given alone is
// a workflow of one target.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dst/sweep/config_error.hpp"
#include "dst/sweep/family.hpp"

namespace dst::sweep {

enum class TargetKind { kFamily, kFit, kPredict, kFigure };

const char* ToString(TargetKind k);

struct SlurmOptions {
  std::string partition;
  std::string account;
  std::string time = "01:00:00";
  std::string memory = "1G";
  int runs_per_task = 1;
  int max_parallel = 16;
};

struct Target {
  std::string name;
  TargetKind kind = TargetKind::kFamily;
  SourceLocation where;
  bool is_default = true;
  // kFamily
  std::optional<Family> family;
  // kFit: `dst fit <fit_kind> TABLE... -o OUTPUT [--binary FIT] ARGS...`
  // kPredict: `dst predict FIT -o OUTPUT --protocol <predict_kind> ARGS...`
  // kFigure: `python3 SCRIPT --results DIR --output OUTPUT [--input PATH]... ARGS...`
  std::string subkind;             // fit kind (binary, clm) or predict protocol
  std::string script;              // kFigure: absolute path
  std::vector<std::string> depends;  // target names (tables, binary_fit, fit, inputs)
  std::string binary_fit;          // kFit: target whose output is passed as --binary-fit
  std::string fit_target;          // kPredict
  std::string output;              // relative to the results folder
  std::vector<std::string> args;
};

struct Workflow {
  std::string name;
  std::string file;
  std::vector<Target> targets;  // dependency order: every target after what it needs
  std::vector<std::string> default_targets;
  SlurmOptions slurm;
  // `results: DIR`: the results folder when --results is not given, relative to the
  // current directory (as --results and the default results/ are); empty: none declared.
  std::string results_dir;
  SourceLocation results_where;

  const Target* Find(const std::string& name) const;
};

// Loads a workflow or (if the file has `family:`) a single family. Every family
// is expanded, so all input errors surface here, before anything runs.
Workflow LoadWorkflow(const std::string& path, const ExpansionLimits& limits = {});

// The named targets plus everything they depend on, in dependency order; the
// default targets when names is empty. Throws ConfigError for unknown names.
std::vector<const Target*> SelectTargets(const Workflow& workflow, const std::vector<std::string>& names);

// Where a target's product lives, relative to the results folder.
std::string TargetOutput(const Target& target);

}  // namespace dst::sweep
