#include "dag.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <fmt/format.h>

#include "dst/sweep/files.hpp"
#include "dst/sweep/record.hpp"
#include "process.hpp"

namespace dst::sweep {

namespace fs = std::filesystem;

namespace {

// A DOT double-quoted string: backslashes and quotes escaped, newlines as \n.
std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string RunNode(const std::string& id) { return Quoted("run:" + id); }
std::string TableNode(const Target& t) { return Quoted("table:" + t.name); }
std::string TargetNode(const Target& t) { return Quoted("target:" + t.name); }

// The node a consumer of target t reads: a family's table, else the target itself.
std::string OutputNode(const Target& t) { return t.kind == TargetKind::kFamily ? TableNode(t) : TargetNode(t); }

std::string FindOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream folders(path ? path : "");
  for (std::string folder; std::getline(folders, folder, ':');) {
    const fs::path candidate = fs::path(folder.empty() ? "." : folder) / name;
    if (::access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate)) return candidate.string();
  }
  return "";
}

}  // namespace

std::string WorkflowDot(const Workflow& workflow, const std::vector<const Target*>& targets,
                        const std::set<std::string>& ids_to_run, const std::set<std::string>& done_ids) {
  std::string dot = fmt::format("digraph {} {{\n  rankdir=LR;\n  node [fontname=\"Helvetica\", fontsize=10];\n",
                                Quoted(workflow.name));
  std::set<std::string> runs_drawn;
  for (const Target* t : targets) {
    if (t->kind == TargetKind::kFamily) {
      const Family& family = *t->family;
      dot += fmt::format("  {} [shape=box, style=bold, label={}];\n", Quoted("family:" + t->name),
                         Quoted("family " + t->name + "\n" + family.name));
      dot += fmt::format("  {} [shape=note, label={}];\n", TableNode(*t), Quoted(family.name + "/table.csv"));
      for (const PlannedRun& run : family.runs) {
        if (runs_drawn.insert(run.id).second) {
          const char* fill = ids_to_run.count(run.id) ? "orange" : done_ids.count(run.id) ? "palegreen" : "white";
          dot += fmt::format("  {} [shape=ellipse, style=filled, fillcolor={}, label={}];\n", RunNode(run.id), fill,
                             Quoted(run.id + "\n" + run.label));
          if (!run.warm_start_from_id.empty())
            dot += fmt::format("  {} -> {} [style=dashed, label=\"warm start\"];\n", RunNode(run.warm_start_from_id),
                               RunNode(run.id));
        }
        dot += fmt::format("  {} -> {};\n", Quoted("family:" + t->name), RunNode(run.id));
        dot += fmt::format("  {} -> {};\n", RunNode(run.id), TableNode(*t));
      }
      continue;
    }
    dot += fmt::format("  {} [shape=component, label={}];\n", TargetNode(*t),
                       Quoted(fmt::format("{} {}\n{}", ToString(t->kind), t->name, TargetOutput(*t))));
    for (const std::string& dep : t->depends) {
      if (const Target* d = workflow.Find(dep)) dot += fmt::format("  {} -> {};\n", OutputNode(*d), TargetNode(*t));
    }
  }
  return dot + "}\n";
}

std::string RenderDot(const std::string& dot_text, const std::string& output) {
  const std::string extension = fs::path(output).extension().string();
  if (extension != ".svg" && extension != ".png" && extension != ".pdf")
    return fmt::format("{}: --dag -o renders .svg, .png or .pdf, not '{}'", output, extension);
  const std::string dot = FindOnPath("dot");
  if (dot.empty())
    return fmt::format("cannot render {}: Graphviz `dot` is not on PATH (Debian: apt-get install graphviz); "
                       "`dst make --dag > graph.dot` prints the graph without it",
                       output);
  const std::string source = output + ".dot.part";
  try {
    if (fs::path(output).has_parent_path()) fs::create_directories(fs::path(output).parent_path());
    WriteFileAtomically(source, dot_text);
  } catch (const std::exception& e) {
    return fmt::format("cannot write {}: {}", source, e.what());
  }
  std::string ignored;
  const int code = RunCapture({dot, "-T" + extension.substr(1), source, "-o", output}, &ignored);
  std::error_code ec;
  fs::remove(source, ec);
  if (code != 0) return fmt::format("`{} -T{} ... -o {}` exited with {}", dot, extension.substr(1), output, code);
  return "";
}

int PrintDag(const std::string& results_dir, const Workflow& workflow, const std::vector<const Target*>& targets,
             const std::set<std::string>& ids_to_run, const std::string& output) {
  std::set<std::string> done;
  for (const Target* t : targets) {
    if (t->kind != TargetKind::kFamily) continue;
    for (const PlannedRun& run : t->family->runs) {
      if (InspectRun(results_dir, run.id).state == RunState::kDone) done.insert(run.id);
    }
  }
  const std::string dot = WorkflowDot(workflow, targets, ids_to_run, done);
  if (output.empty()) {
    fmt::print("{}", dot);
    return 0;
  }
  if (std::string problem = RenderDot(dot, output); !problem.empty()) {
    fmt::print(stderr, "{}\n", problem);
    return 1;
  }
  fmt::print("wrote {}\n", output);
  return 0;
}

}  // namespace dst::sweep
