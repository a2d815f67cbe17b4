// The end states of a results folder: which file a warm start reads, the end
// states dst make writes from run.h5, and a forced attempt's end state.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dst/engine/end_state.hpp"
#include "dst/sweep/executor.hpp"
#include "dst/sweep/files.hpp"
#include "dst/sweep/record.hpp"
#include "warm_start_inputs.hpp"
#include "test_support.hpp"

namespace dst::sweep {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

// A finished run's archive of four disks (two free, one per wall row) with one spring.
RunArchive FourDisks() {
  RunArchive a;
  a.provenance.config_hash = "four";
  a.provenance.resolved_yaml = "four: disks\n";
  SystemState& s = a.state;
  s.n_free = 2;
  s.n_bottom = 1;
  s.n_top = 1;
  s.p.resize(4);
  s.p.x = {1.0, 2.0, 1.5, 1.5};
  s.p.y = {1.0, 1.5, 0.0, 3.0};
  s.p.radius = {0.5, 0.6, 0.5, 0.5};
  s.p.kind = {ParticleKind::kFree, ParticleKind::kFree, ParticleKind::kBottomWall, ParticleKind::kTopWall};
  s.p.vx = {0.25, -0.25, 0.0, 0.0};
  s.lx = 4.0;
  s.y_top = 3.0;
  a.history = {{0}, {1}, {0.01}, {-0.02}};
  return a;
}

TEST(WarmStartInput, RunH5FirstThenAnIntactEndStateElseWhy) {
  ScratchDir dir;
  const std::string results = dir.path().string();
  const RunPaths source = PathsFor(results, "src");
  EXPECT_EQ(source.end_state, (fs::path(source.dir) / "end_state.h5").string());

  WarmStartInput none = FindWarmStartInput(results, "src");
  EXPECT_EQ(none.path, "");
  EXPECT_EQ(none.problem, "it has neither run.h5 nor end_state.h5");

  fs::create_directories(source.dir);
  WriteEndState(source.end_state, EndStateOf(FourDisks()));
  WarmStartInput end = FindWarmStartInput(results, "src");
  EXPECT_EQ(end.path, fs::absolute(source.end_state).string());
  EXPECT_TRUE(end.from_end_state);
  EXPECT_EQ(end.problem, "");

  WriteRunArchive(source.run_h5, FourDisks(), /*with_checkpoint=*/true);
  WarmStartInput run = FindWarmStartInput(results, "src");
  EXPECT_EQ(run.path, fs::absolute(source.run_h5).string());
  EXPECT_FALSE(run.from_end_state);

  // A damaged end state never starts a run.
  fs::remove(source.run_h5);
  fs::resize_file(source.end_state, 100);
  WarmStartInput damaged = FindWarmStartInput(results, "src");
  EXPECT_EQ(damaged.path, "");
  EXPECT_NE(damaged.problem.find("it has no run.h5 and its end_state.h5 is damaged: "), std::string::npos)
      << damaged.problem;
  EXPECT_NE(damaged.problem.find("end_state.h5"), std::string::npos);
}

// dst make writes a done run's missing (or damaged) end state from its run.h5,
// with the unit attributes of the run's control mode; without run.h5 there is
// nothing to write it from.
TEST(EndStateFromRunFile, WrittenWhereMissingOrDamagedAndRunH5IsThere) {
  ScratchDir dir;
  const std::string results = dir.path().string();
  const RunPaths paths = PathsFor(results, "done");
  EXPECT_FALSE(LacksEndState(results, "done"));  // no run.h5
  fs::create_directories(paths.dir);
  const RunArchive a = FourDisks();
  WriteRunArchive(paths.run_h5, a, /*with_checkpoint=*/true);
  EXPECT_TRUE(LacksEndState(results, "done"));

  WriteEndStateFromRunFile(results, "done", ControlMode::kVolume);
  EXPECT_FALSE(LacksEndState(results, "done"));
  const EndState back = ReadEndState(paths.end_state);
  EXPECT_EQ(back.state.p.x, a.state.p.x);
  EXPECT_EQ(back.state.p.vx, a.state.p.vx);
  EXPECT_EQ(back.history.xi_y, a.history.xi_y);
  EXPECT_EQ(back.provenance.config_hash, "four");
  // Units follow the run's control mode (f_cl = 1 under volume control).
  EXPECT_NE(ReadFileText(paths.end_state)->find("f_cl eta_0-1"), std::string::npos);

  fs::resize_file(paths.end_state, 100);
  EXPECT_TRUE(LacksEndState(results, "done"));
  fs::remove(paths.run_h5);
  EXPECT_FALSE(LacksEndState(results, "done"));
  EXPECT_THROW(WriteEndStateFromRunFile(results, "done", ControlMode::kPressure), std::runtime_error);
}

nlohmann::json CompletedSummary() {
  nlohmann::json s = {{"schema", "dst.run_summary"}, {"schema_version", 1}, {"termination", "completed"},
                      {"message", ""}, {"samples", 100}};
  for (const char* k : {"phi", "phi_err", "eta", "eta_err", "mu", "mu_err", "chi_f", "chi_f_err", "z", "z_err",
                        "pressure", "pressure_err", "J", "fcl_pd", "rate", "strain", "steps", "wall_seconds",
                        "transient_strain"})
    s[k] = 1.0;
  return s;
}

// A successful forced attempt's end state replaces the run's with its run.h5; an
// attempt that left none takes the old one away (it is the old state).
TEST(ForcedRun, TheEndStateGoesWithItsRunH5) {
  ScratchDir dir;
  const std::string results = dir.path().string();
  RunTask task;
  task.run.id = "abcd";
  task.forced = true;
  task.in_warm_start_family = true;
  RecordInput old;
  old.id = "abcd";
  old.summary = CompletedSummary();
  WriteRecord(results, old);
  dir.Write("runs/abcd/end_state.h5", "old state");
  dir.Write("runs/abcd/forced/summary.json", CompletedSummary().dump());
  dir.Write("runs/abcd/forced/run.h5", "new state");
  dir.Write("runs/abcd/forced/end_state.h5", "new end state");
  ASSERT_EQ(FinishRun(results, task, 0, 0, "fake").outcome, RunOutcome::kDone);
  EXPECT_EQ(*ReadFileText(PathsFor(results, "abcd").end_state), "new end state");

  dir.Write("runs/abcd/forced/summary.json", CompletedSummary().dump());
  dir.Write("runs/abcd/forced/run.h5", "newer state");
  ASSERT_EQ(FinishRun(results, task, 0, 0, "fake").outcome, RunOutcome::kDone);
  EXPECT_FALSE(fs::exists(PathsFor(results, "abcd").end_state));
  EXPECT_EQ(*ReadFileText(PathsFor(results, "abcd").run_h5), "newer state");
}

// Only a run another run may start from keeps its end state (it is committed);
// outside warm-start families run.h5 holds the same state.
TEST(FinishedRun, KeepsItsEndStateOnlyInAWarmStartFamily) {
  for (const bool in_chain : {true, false}) {
    ScratchDir dir;
    const std::string results = dir.path().string();
    RunTask task;
    task.run.id = "abcd";
    task.in_warm_start_family = in_chain;
    dir.Write("runs/abcd/summary.json", CompletedSummary().dump());
    dir.Write("runs/abcd/run.h5", "state");
    dir.Write("runs/abcd/end_state.h5", "end state");
    ASSERT_EQ(FinishRun(results, task, 0, 0, "fake").outcome, RunOutcome::kDone);
    EXPECT_EQ(fs::exists(PathsFor(results, "abcd").end_state), in_chain) << "in a warm-start family: " << in_chain;
    EXPECT_TRUE(fs::exists(PathsFor(results, "abcd").record));
  }
}

}  // namespace
}  // namespace dst::sweep
