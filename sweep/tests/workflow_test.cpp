#include "dst/sweep/workflow.hpp"

#include <gtest/gtest.h>
#include <algorithm>
#include <sstream>

#include "dst/sweep/files.hpp"
#include "dst/sweep/make.hpp"
#include "dst/sweep/record.hpp"
#include "dst/sweep/table.hpp"
#include "test_support.hpp"

namespace dst::sweep {
namespace {

using testing::ScratchDir;

const char* kFamily = "family: fam\nprotocol: binary\nbase:\n  system: {n: 200, lx: 16}\n"
                      "values:\n  frictional_fraction: [0, 1]\n  J: 0.01\n";

TEST(Workflow, FamilyFileAloneIsAWorkflowOfOne) {
  ScratchDir dir;
  Workflow w = LoadWorkflow(dir.Write("fam.yaml", kFamily));
  ASSERT_EQ(w.targets.size(), 1u);
  EXPECT_EQ(w.targets[0].name, "fam");
  EXPECT_EQ(w.targets[0].family->runs.size(), 2u);
}

TEST(Workflow, TargetsComeInDependencyOrderAndSelectionBringsDependencies) {
  ScratchDir dir;
  dir.Write("fam.yaml", kFamily);
  Workflow w = LoadWorkflow(dir.Write("wf.yaml", "workflow: wf\ntargets:\n"
                                                 "  plot: {figure: p.py, inputs: [fit], default: false}\n"
                                                 "  fit: {fit: binary, tables: [fam]}\n"
                                                 "  fam: {family: fam.yaml}\n"));
  ASSERT_EQ(w.targets.size(), 3u);
  EXPECT_EQ(w.targets[0].name, "fam");
  EXPECT_EQ(w.targets[1].name, "fit");
  EXPECT_EQ(w.targets[2].name, "plot");
  auto defaults = SelectTargets(w, {});
  EXPECT_EQ(defaults.size(), 2u);  // plot is not a default target
  auto plot = SelectTargets(w, {"plot"});
  EXPECT_EQ(plot.size(), 3u);
  EXPECT_EQ(TargetOutput(*w.Find("fit")), "fits/fit.json");
  EXPECT_EQ(TargetOutput(*w.Find("fam")), "fam/table.csv");
  EXPECT_THROW(SelectTargets(w, {"plto"}), ConfigError);
}

TEST(Workflow, TwoTargetsMayNotShareAFamily) {
  ScratchDir dir;
  dir.Write("fam.yaml", kFamily);
  try {
    LoadWorkflow(dir.Write("wf.yaml", "workflow: wf\ntargets:\n  a: {family: fam.yaml}\n  b: {family: fam.yaml}\n"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line, 4);
    EXPECT_NE(std::string(e.what()).find("already target 'a'"), std::string::npos) << e.what();
  }
}

TEST(Workflow, DeclaredResultsFolderIsUsedUnlessTheCommandLineGivesOne) {
  ScratchDir dir;
  dir.Write("fam.yaml", kFamily);
  Workflow w = LoadWorkflow(dir.Write("wf.yaml", "workflow: wf\nresults: out/quick/\ntargets:\n  a: {family: fam.yaml}\n"));
  EXPECT_EQ(w.results_dir, "out/quick");  // the trailing '/' dropped
  EXPECT_EQ(w.results_where.line, 2);
  EXPECT_EQ(ChooseResultsFolder(w, "").path, "out/quick");
  EXPECT_NE(ChooseResultsFolder(w, "").origin.find("wf.yaml:2:10"), std::string::npos);
  EXPECT_EQ(ChooseResultsFolder(w, "elsewhere").path, "elsewhere");
  EXPECT_EQ(ChooseResultsFolder(w, "elsewhere").origin, "--results");
  Workflow undeclared = LoadWorkflow(dir.Write("plain.yaml", "workflow: wf\ntargets:\n  a: {family: fam.yaml}\n"));
  EXPECT_EQ(ChooseResultsFolder(undeclared, "").path, "results");
  EXPECT_EQ(ChooseResultsFolder(undeclared, "").origin, "default");
}

TEST(Workflow, ResultsFolderMustStayBelowTheCurrentDirectory) {
  ScratchDir dir;
  dir.Write("fam.yaml", kFamily);
  for (const char* bad : {"/abs/results", "../outside", "a/../../b", "'.'", "\"\"", "[a]", "{a: 1}", "~"}) {
    const std::string text = std::string("workflow: wf\nresults: ") + bad + "\ntargets:\n  a: {family: fam.yaml}\n";
    try {
      LoadWorkflow(dir.Write("wf.yaml", text));
      ADD_FAILURE() << "accepted results: " << bad;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.line, 2) << bad << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("results"), std::string::npos) << e.what();
    }
  }
}

// A done record for every run of the family: every summary number 0.5, J as given
// (what the run says it imposed).
void WriteRecordsImposingJ(const std::string& results, const Family& family, double J) {
  for (const PlannedRun& run : family.runs) {
    RecordInput r;
    r.id = run.id;
    r.summary = {{"schema", "dst.run_summary"}, {"schema_version", 1}, {"termination", "completed"}};
    for (const char* k : {"phi", "phi_err", "eta", "eta_err", "mu", "mu_err", "chi_f", "chi_f_err", "z", "z_err",
                          "pressure", "pressure_err", "fcl_pd", "rate", "strain", "steps", "wall_seconds",
                          "transient_strain"}) {
      r.summary[k] = 0.5;
    }
    r.summary["J"] = J;
    WriteRecord(results, r);
  }
}

TEST(Table, ARecordWhoseImposedJDisagreesWithItsFamilyIsABugNotARow) {
  ScratchDir dir;
  Workflow w = LoadWorkflow(dir.Write("fam.yaml", kFamily));
  const Family& family = *w.targets[0].family;
  const std::string results = (dir.path() / "results").string();
  WriteRecordsImposingJ(results, family, 0.02);  // the family imposes 0.01
  try {
    BuildFamilyTable(results, family);
    FAIL() << "a table was built from records that contradict their family";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("J = 0.02"), std::string::npos) << e.what();
  }
}

TEST(Table, HeaderNamesUnitsAndColumnsThenOneRowPerRun) {
  ScratchDir dir;
  Workflow w = LoadWorkflow(dir.Write("fam.yaml", kFamily));
  const Family& family = *w.targets[0].family;
  const std::string results = (dir.path() / "results").string();
  WriteRecordsImposingJ(results, family, 0.01);  // what the runs imposed: the family's J
  std::string table = BuildFamilyTable(results, family);
  std::istringstream in(table);
  std::string units, header, row;
  std::getline(in, units);
  std::getline(in, header);
  EXPECT_EQ(units.rfind("# J = eta0*gammadot/P; fcl = f_cl/(P d)", 0), 0u);
  EXPECT_EQ(header.rfind("run_id,family,protocol,model,J,fcl,fcl_gd,frictional_fraction,phi_target,rate", 0), 0u);
  for (const char* column : {"phi", "phi_err", "eta", "eta_err", "mu", "mu_err", "chi_f", "chi_f_err", "z", "z_err",
                             "pressure", "pressure_err", "strain"}) {
    EXPECT_NE(("," + header + ",").find(std::string(",") + column + ","), std::string::npos) << column;
  }
  std::getline(in, row);
  EXPECT_EQ(row.rfind(family.runs[0].id + ",fam,binary,binary,0.01,nan,nan,0,nan,nan", 0), 0u) << row;
  {
    // A record made before chi_f_force existed gives nan there, not an error.
    const auto split = [](const std::string& line) {
      std::vector<std::string> cells;
      std::stringstream ss(line);
      for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
      return cells;
    };
    const auto names = split(header), cells = split(row);
    ASSERT_EQ(names.size(), cells.size());
    const auto at = [&](const std::string& name) {
      return cells[std::find(names.begin(), names.end(), name) - names.begin()];
    };
    ASSERT_NE(std::find(names.begin(), names.end(), "chi_f_force"), names.end());
    EXPECT_EQ(at("chi_f_force"), "nan");
    EXPECT_EQ(at("chi_f_force_err"), "nan");
    EXPECT_EQ(at("chi_f"), "0.5");
  }
  int rows = 1;
  while (std::getline(in, row)) ++rows;
  EXPECT_EQ(rows, 2);
}

}  // namespace
}  // namespace dst::sweep
