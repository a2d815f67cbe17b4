#include "dst/sweep/workflow.hpp"

#include <gtest/gtest.h>
#include <algorithm>
#include <filesystem>
#include <sstream>

#include "dst/sweep/files.hpp"
#include "dst/sweep/make.hpp"
#include "dst/sweep/record.hpp"
#include "dst/sweep/sha256.hpp"
#include "schema_validator.hpp"
#include "table.hpp"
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

TEST(Table, HeaderFirstThenOneRowPerRun) {
  ScratchDir dir;
  Workflow w = LoadWorkflow(dir.Write("fam.yaml", kFamily));
  const Family& family = *w.targets[0].family;
  const std::string results = (dir.path() / "results").string();
  WriteRecordsImposingJ(results, family, 0.01);  // what the runs imposed: the family's J
  std::string table = BuildFamilyTable(results, family).csv;
  std::istringstream in(table);
  std::string header, row;
  std::getline(in, header);  // the first line: plain CSV, no comment lines (issue 22)
  EXPECT_EQ(table.find('#'), std::string::npos) << table;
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

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
  return cells;
}

// table.json is schemas/table.schema.json's, and lists the CSV's columns in order,
// each with a unit and a description.
TEST(Table, TableJsonDescribesEveryColumnInCsvOrder) {
  ScratchDir dir;
  Workflow w = LoadWorkflow(dir.Write("fam.yaml", kFamily));
  const Family& family = *w.targets[0].family;
  const std::string results = (dir.path() / "results").string();
  WriteRecordsImposingJ(results, family, 0.01);
  const FamilyTable table = BuildFamilyTable(results, family);
  const YAML::Node as_yaml = YAML::Load(table.metadata);  // JSON is YAML: the validator walks yaml-cpp trees
  const auto finding = ValidateAgainstSchema(as_yaml, "table.schema.json");
  EXPECT_FALSE(finding) << finding->key_path << ": " << finding->message << "\n" << table.metadata;
  const nlohmann::json meta = nlohmann::json::parse(table.metadata);
  nlohmann::json without_unit = meta;
  without_unit["columns"][0].erase("unit");
  EXPECT_TRUE(ValidateAgainstSchema(YAML::Load(without_unit.dump()), "table.schema.json")) << "the schema checks nothing";
  EXPECT_EQ(meta["schema"], "dst.table");
  EXPECT_EQ(meta["schema_version"], 1);
  EXPECT_EQ(meta["table"], "table.csv");
  EXPECT_EQ(meta["table_sha256"], Sha256Hex(table.csv));
  EXPECT_EQ(meta["partial"], false);
  EXPECT_EQ(meta["runs_done"], 2);
  EXPECT_EQ(meta["runs_total"], 2);
  EXPECT_FALSE(meta.contains("partial_reason"));
  const std::vector<std::string> header = SplitCsvLine(table.csv.substr(0, table.csv.find('\n')));
  ASSERT_EQ(meta["columns"].size(), header.size());
  for (std::size_t i = 0; i < header.size(); ++i) {
    const nlohmann::json& column = meta["columns"][i];
    EXPECT_EQ(column["name"], header[i]) << i;
    EXPECT_FALSE(column["description"].get<std::string>().empty()) << header[i];
    const bool text = column["dtype"] == "string";
    EXPECT_EQ(column["unit"].get<std::string>().empty(), text) << header[i] << ": a number has a unit, text none";
  }
  const auto column = [&](const std::string& name) {
    for (const auto& c : meta["columns"])
      if (c["name"] == name) return c;
    return nlohmann::json();
  };
  EXPECT_EQ(column("eta")["unit"], "eta0");
  EXPECT_EQ(column("eta_err")["unit"], "eta0");
  EXPECT_EQ(column("J")["unit"], "1");
  EXPECT_EQ(column("pressure")["unit"], "P (pressure control) or f_cl/d (volume control)");
  EXPECT_EQ(column("replicas")["dtype"], "int64");
  EXPECT_EQ(column("run_id")["dtype"], "string");
}

// A --no-runs table of a family with a run missing says so in table.json, and the
// complete table written over it says it no longer is; the CSV is plain either way.
TEST(Table, PartialStateRoundTripsThroughTableJson) {
  ScratchDir dir;
  Workflow w = LoadWorkflow(dir.Write("fam.yaml", kFamily));
  const Family& family = *w.targets[0].family;
  const std::string results = (dir.path() / "results").string();
  WriteRecordsImposingJ(results, family, 0.01);
  const std::string record = PathsFor(results, family.runs[1].id).record;
  const std::string saved = ReadFileText(record).value();
  std::filesystem::remove(record);
  const std::string path = FamilyTablePath(results, family);
  ASSERT_TRUE(WriteFamilyTable(path, BuildFamilyTable(results, family, /*only_done=*/true)));
  const std::string partial_csv = ReadFileText(path).value();
  EXPECT_EQ(partial_csv.rfind("run_id,", 0), 0u) << partial_csv;
  EXPECT_EQ(std::count(partial_csv.begin(), partial_csv.end(), '\n'), 2) << "the header and the done run";
  nlohmann::json meta = nlohmann::json::parse(ReadFileText(TableMetadataPath(path)).value());
  EXPECT_EQ(std::filesystem::path(TableMetadataPath(path)).filename(), "table.json");
  EXPECT_EQ(meta["partial"], true);
  EXPECT_EQ(meta["runs_done"], 1);
  EXPECT_EQ(meta["runs_total"], 2);
  EXPECT_EQ(meta["partial_reason"], "1 of 2 runs done (dst make --no-runs)");
  EXPECT_EQ(meta["table_sha256"], Sha256Hex(partial_csv));
  EXPECT_FALSE(WriteFamilyTable(path, BuildFamilyTable(results, family, /*only_done=*/true))) << "nothing changed";

  WriteFileAtomically(record, saved);
  ASSERT_TRUE(WriteFamilyTable(path, BuildFamilyTable(results, family)));
  meta = nlohmann::json::parse(ReadFileText(TableMetadataPath(path)).value());
  EXPECT_EQ(meta["partial"], false);
  EXPECT_EQ(meta["runs_done"], 2);
  EXPECT_FALSE(meta.contains("partial_reason"));
  EXPECT_EQ(meta["table_sha256"], Sha256Hex(ReadFileText(path).value()));
}

// Tables committed before issue 22 open with '#' lines; the sweep still reads their run ids.
TEST(Table, OlderPhysicsVersionReadsBothLayouts) {
  ScratchDir dir;
  Workflow w = LoadWorkflow(dir.Write("fam.yaml", kFamily));
  const Family& family = *w.targets[0].family;
  const std::string results = (dir.path() / "results").string();
  WriteRecordsImposingJ(results, family, 0.01);
  // Mark the first run's record as made by another physics version.
  const std::string record_path = PathsFor(results, family.runs[0].id).record;
  nlohmann::json record = nlohmann::json::parse(ReadFileText(record_path).value());
  record["physics_version"] = dst::kPhysicsVersion + 7;
  WriteFileAtomically(record_path, record.dump());
  const std::string csv = BuildFamilyTable(results, family).csv;
  const std::string header_first = dir.Write("new.csv", csv);
  const std::string commented = dir.Write("old.csv", "# J = eta0*gammadot/P; fcl = f_cl/(P d)\n"
                                                     "# partial: 2 of 3 runs done (dst make --no-runs)\n" + csv);
  EXPECT_EQ(OlderPhysicsVersionOfTable(results, header_first), dst::kPhysicsVersion + 7);
  EXPECT_EQ(OlderPhysicsVersionOfTable(results, commented), dst::kPhysicsVersion + 7);
}

}  // namespace
}  // namespace dst::sweep
