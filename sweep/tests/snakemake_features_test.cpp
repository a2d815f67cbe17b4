// dst make as Snakemake and signac users expect: forced attempts that keep the
// finished record until they succeed, warm-start source hashes, target-error
// warnings, `dst find` matching, --explain diffs and the --dag graph.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dst/sweep/config_error.hpp"
#include "dag.hpp"
#include "dst/sweep/executor.hpp"
#include "explain.hpp"
#include "dst/sweep/files.hpp"
#include "dst/sweep/find.hpp"
#include "dst/sweep/record.hpp"
#include "dst/sweep/workflow.hpp"
#include "test_support.hpp"

namespace dst::sweep {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

nlohmann::json CompletedSummary(double eta, double eta_err) {
  nlohmann::json s = {{"schema", "dst.run_summary"}, {"schema_version", 1}, {"termination", "completed"},
                      {"message", ""}};
  for (const char* k : {"phi", "phi_err", "mu", "mu_err", "chi_f", "chi_f_err", "z", "z_err", "pressure",
                        "pressure_err", "J", "fcl_pd", "rate", "strain", "steps", "wall_seconds", "transient_strain"}) {
    s[k] = 1.0;
  }
  s["eta"] = eta;
  s["eta_err"] = eta_err;
  s["samples"] = 100;
  return s;
}

TEST(ForcedRun, AFailedAttemptLeavesTheRecordAndASuccessfulOneReplacesIt) {
  ScratchDir dir;
  const std::string results = dir.path().string();
  RunTask task;
  task.run.id = "abcd";
  task.families = {"fam"};
  RecordInput old;
  old.id = "abcd";
  old.families = {"fam"};
  old.resolved_yaml = "x: 1\n";
  old.summary = CompletedSummary(10, 0.1);
  WriteRecord(results, old);
  dir.Write("runs/abcd/run.h5", "old state");
  const std::string old_record = *ReadFileText(PathsFor(results, "abcd").record);

  task.forced = true;
  const RunPaths attempt = AttemptPaths(results, task);
  EXPECT_EQ(attempt.dir, (fs::path(results) / "runs/abcd/forced").string());
  EXPECT_EQ(attempt.record, PathsFor(results, "abcd").record);  // the record stays where it is
  nlohmann::json failed = CompletedSummary(10, 0.1);
  failed["termination"] = "blow_up";
  dir.Write("runs/abcd/forced/summary.json", failed.dump());
  EXPECT_EQ(FinishRun(results, task, 1, 0, "fake").outcome, RunOutcome::kFailed);
  EXPECT_EQ(*ReadFileText(PathsFor(results, "abcd").record), old_record);
  EXPECT_EQ(*ReadFileText(PathsFor(results, "abcd").run_h5), "old state");
  // The old record still counts (the stand-in run.h5 is not HDF5, which InspectRun
  // would judge damaged: judge the record alone, as a fresh clone has it).
  fs::rename(PathsFor(results, "abcd").run_h5, (fs::path(results) / "old_state").string());
  EXPECT_EQ(InspectRun(results, "abcd").state, RunState::kDone);
  fs::rename((fs::path(results) / "old_state").string(), PathsFor(results, "abcd").run_h5);

  dir.Write("runs/abcd/forced/summary.json", CompletedSummary(20, 0.1).dump());
  dir.Write("runs/abcd/forced/run.h5", "new state");
  EXPECT_EQ(FinishRun(results, task, 0, 0, "fake").outcome, RunOutcome::kDone);
  EXPECT_EQ(*ReadFileText(PathsFor(results, "abcd").run_h5), "new state");
  auto record = nlohmann::json::parse(*ReadFileText(PathsFor(results, "abcd").record));
  EXPECT_EQ(record["summary"]["eta"], 20);
  EXPECT_FALSE(fs::exists(attempt.dir));
}

TEST(WarmStartSource, TheRecordHoldsTheHashOfItsSourcesRecord) {
  ScratchDir dir;
  const std::string results = dir.path().string();
  RecordInput source;
  source.id = "src1";
  source.summary = CompletedSummary(10, 0.1);
  WriteRecord(results, source);
  RunTask task;
  task.run.id = "down";
  task.run.warm_start_from_id = "src1";
  dir.Write("runs/down/summary.json", CompletedSummary(10, 0.1).dump());
  ASSERT_EQ(FinishRun(results, task, 0, 0, "fake").outcome, RunOutcome::kDone);
  EXPECT_EQ(StoredSourceRecordHash(results, "down"), RecordHash(results, "src1"));
  EXPECT_FALSE(RecordHash(results, "src1").empty());
  EXPECT_EQ(StoredSourceRecordHash(results, "src1"), "");  // no source, no field
}

TEST(TargetError, CompletedAboveTheTargetWarns) {
  EXPECT_EQ(TargetErrorWarning(CompletedSummary(10, 1.1), 0.03),
            "run.target_rel_error 0.03 not reached: eta relative error 0.11");
  EXPECT_EQ(TargetErrorWarning(CompletedSummary(10, 0.2), 0.03), "");
  EXPECT_EQ(TargetErrorWarning(CompletedSummary(10, 1.1), 0), "");  // no target set
  nlohmann::json reached = CompletedSummary(10, 1.1);
  reached["termination"] = "target_error_reached";
  EXPECT_EQ(TargetErrorWarning(reached, 0.03), "");
  nlohmann::json no_error = CompletedSummary(10, 1.1);
  no_error["eta_err"] = nullptr;  // NaN in JSON
  EXPECT_NE(TargetErrorWarning(no_error, 0.03), "");
}

TEST(Find, ValuesCompareAsTheLoaderReadsThem) {
  const std::string yaml = "control:\n  J: 0.001\n  mode: pressure\nfriction:\n  fcl: 0.01\nsystem:\n  n: 200\n";
  EXPECT_TRUE(MatchesQuery(yaml, ParseFindQuery({"control.J=1e-3", "friction.fcl=0.01"})));
  EXPECT_TRUE(MatchesQuery(yaml, ParseFindQuery({"system.n=200.0"})));
  EXPECT_TRUE(MatchesQuery(yaml, ParseFindQuery({"control.mode=pressure"})));
  EXPECT_FALSE(MatchesQuery(yaml, ParseFindQuery({"control.J=1e-3", "friction.fcl=0.1"})));
  EXPECT_FALSE(MatchesQuery(yaml, ParseFindQuery({"control.mode=volume"})));
  EXPECT_THROW(ParseFindQuery({"control.JJ=1"}), ConfigError);
  EXPECT_THROW(ParseFindQuery({"control.J"}), ConfigError);
}

TEST(Explain, ChangedKeysWithOldAndNewValues) {
  EXPECT_EQ(DescribeConfigChange("control:\n  J: 0.03\nrun:\n  strain: 3\n", "control:\n  J: 0.05\nrun:\n  strain: 3\n"),
            "control.J: 0.03 → 0.05");
  EXPECT_EQ(FlattenCanonicalYaml("run:\n  strain: 3\n  dt_factor: 0.4\n").at("run.dt_factor"), "0.4");
}

TEST(Dag, FamiliesRunsTablesTargetsAndWarmStarts) {
  ScratchDir dir;
  dir.Write("fam.yaml", "family: fam\nprotocol: const_fcl_pd\nwarm_start: along J\nbase:\n  system: {n: 200, lx: 16}\n"
                        "values:\n  fcl: 0.1\n  J: [0.01, 0.02]\n");
  dir.Write("fig.py", "");
  const Workflow w = LoadWorkflow(dir.Write("wf.yaml", "workflow: wf\ntargets:\n  fam: {family: fam.yaml}\n"
                                                       "  plot: {figure: fig.py, inputs: [fam], output: figs/p}\n"));
  const std::vector<const Target*> targets = SelectTargets(w, {});
  const auto& runs = w.Find("fam")->family->runs;
  ASSERT_EQ(runs.size(), 2u);
  const PlannedRun& fresh = runs[0].warm_start_from_id.empty() ? runs[0] : runs[1];
  const PlannedRun& warm = runs[0].warm_start_from_id.empty() ? runs[1] : runs[0];
  const std::string dot = WorkflowDot(w, targets, {warm.id}, {fresh.id});
  EXPECT_NE(dot.find("digraph \"wf\""), std::string::npos) << dot;
  EXPECT_NE(dot.find("\"run:" + fresh.id + "\" -> \"run:" + warm.id + "\" [style=dashed"), std::string::npos) << dot;
  EXPECT_NE(dot.find("\"run:" + warm.id + "\" [shape=ellipse, style=filled, fillcolor=orange"), std::string::npos);
  EXPECT_NE(dot.find("\"run:" + fresh.id + "\" [shape=ellipse, style=filled, fillcolor=palegreen"), std::string::npos);
  EXPECT_NE(dot.find("\"table:fam\" -> \"target:plot\""), std::string::npos) << dot;
  EXPECT_NE(RenderDot(dot, (dir.path() / "g.txt").string()).find("not '.txt'"), std::string::npos);
}

}  // namespace
}  // namespace dst::sweep
