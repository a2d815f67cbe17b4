// `dst make --dag`: the workflow's graph of families, runs, tables, fits,
// predictions and figures as Graphviz DOT, optionally rendered by `dot`.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "dst/sweep/workflow.hpp"

namespace dst::sweep {

// DOT text: a box per family, an ellipse per run (filled green when done, orange
// when `dst make` would run it), a note per table, a component per fit,
// prediction and figure; solid edges for data, dashed ones for warm starts.
// ids_to_run: the runs the plan would execute; done_ids: the runs already done.
std::string WorkflowDot(const Workflow& workflow, const std::vector<const Target*>& targets,
                        const std::set<std::string>& ids_to_run, const std::set<std::string>& done_ids);

// Renders DOT to output (its extension, .svg, .png or .pdf, picks the format) with
// `dot` from PATH. Returns "" or what went wrong (dot not installed, an unknown
// extension, dot's failure).
std::string RenderDot(const std::string& dot_text, const std::string& output);

// --dag: the graph on stdout, or rendered to output when it is not empty (then
// "wrote OUTPUT"); nothing runs. Returns the exit code: 1 when rendering failed.
int PrintDag(const std::string& results_dir, const Workflow& workflow, const std::vector<const Target*>& targets,
             const std::set<std::string>& ids_to_run, const std::string& output);

}  // namespace dst::sweep
