#include "dst/sweep/record.hpp"

#include <unistd.h>

#include <gtest/gtest.h>

#include "dst/sweep/claim.hpp"
#include "dst/sweep/executor.hpp"
#include "dst/sweep/files.hpp"
#include "test_support.hpp"

namespace dst::sweep {
namespace {

using testing::ScratchDir;

nlohmann::json ValidSummary() {
  nlohmann::json s = {{"schema", "dst.run_summary"}, {"schema_version", 1}, {"termination", "completed"},
                      {"message", ""}};
  for (const char* k : {"phi", "phi_err", "eta", "eta_err", "mu", "mu_err", "chi_f", "chi_f_err", "z", "z_err",
                        "pressure", "pressure_err", "J", "fcl_pd", "rate", "strain", "steps", "wall_seconds",
                        "transient_strain"}) {
    s[k] = 1.0;
  }
  return s;
}

RecordInput Input(const std::string& id) {
  RecordInput r;
  r.id = id;
  r.families = {"fam"};
  r.resolved_yaml = "x: 1\n";
  r.summary = ValidSummary();
  return r;
}

TEST(Record, StatesFollowTheFiles) {
  ScratchDir dir;
  const std::string results = dir.path().string();
  EXPECT_EQ(InspectRun(results, "aaaa").state, RunState::kMissing);
  RunPaths p = PathsFor(results, "aaaa");
  dir.Write("runs/aaaa/checkpoint.h5", "x");
  EXPECT_EQ(InspectRun(results, "aaaa").state, RunState::kPartial);
  dir.Write("runs/aaaa/failed.json", R"({"reason": "blow_up: overlap"})");
  RunStatus failed = InspectRun(results, "aaaa");
  EXPECT_EQ(failed.state, RunState::kFailed);
  EXPECT_NE(failed.reason.find("blow_up: overlap"), std::string::npos);
  WriteRecord(results, Input("aaaa"));
  EXPECT_EQ(InspectRun(results, "aaaa").state, RunState::kDone);
}

TEST(Record, DoneWithoutRunH5) {
  ScratchDir dir;
  WriteRecord(dir.path().string(), Input("bbbb"));
  EXPECT_FALSE(std::filesystem::exists(PathsFor(dir.path().string(), "bbbb").run_h5));
  EXPECT_EQ(InspectRun(dir.path().string(), "bbbb").state, RunState::kDone);
}

TEST(Record, InvalidRecordsAreNotDone) {
  ScratchDir dir;
  const std::string results = dir.path().string();
  WriteRecord(results, Input("cccc"));
  std::string path = PathsFor(results, "cccc").record;
  auto record = nlohmann::json::parse(*ReadFileText(path));

  auto with = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json r = record;
    edit(r);
    WriteFileAtomically(path, r.dump());
    return InspectRun(results, "cccc");
  };
  EXPECT_EQ(with([](auto& r) { r["schema_version"] = 0; }).state, RunState::kInvalid);
  EXPECT_EQ(with([](auto& r) { r["id"] = "dddd"; }).state, RunState::kInvalid);
  EXPECT_EQ(with([](auto& r) { r["physics_version"] = 0; }).state, RunState::kInvalid);
  EXPECT_EQ(with([](auto& r) { r["summary"]["termination"] = "blow_up"; }).state, RunState::kInvalid);
  EXPECT_EQ(with([](auto& r) { r["summary"].erase("eta"); }).state, RunState::kInvalid);
  EXPECT_EQ(with([](auto& r) { r["summary"]["termination"] = "target_error_reached"; }).state, RunState::kDone);
  WriteFileAtomically(path, "{ half a rec");
  EXPECT_EQ(InspectRun(results, "cccc").state, RunState::kInvalid);
}

// A run that measured nothing never counts as done: the engine's no_measurement,
// and records of older engines that ended such runs "completed" (too few samples
// for an error bar, a band with no disk area: phi 0 or NaN).
TEST(Record, ARunThatMeasuredNothingIsNeverDone) {
  ScratchDir dir;
  const std::string results = dir.path().string();
  WriteRecord(results, Input("eeee"));
  const std::string path = PathsFor(results, "eeee").record;
  const auto record = nlohmann::json::parse(*ReadFileText(path));
  auto with = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json r = record;
    edit(r);
    WriteFileAtomically(path, r.dump());
    return InspectRun(results, "eeee");
  };
  EXPECT_EQ(with([](auto& r) { r["summary"]["samples"] = 40; }).state, RunState::kDone);
  const RunStatus none = with([](auto& r) { r["summary"]["samples"] = 0; });
  EXPECT_EQ(none.state, RunState::kInvalid);
  EXPECT_NE(none.reason.find("measured nothing: 0 sample(s)"), std::string::npos) << none.reason;
  EXPECT_EQ(with([](auto& r) { r["summary"]["samples"] = 3; }).state, RunState::kInvalid);
  const RunStatus empty_band = with([](auto& r) { r["summary"]["phi"] = 0.0; });
  EXPECT_EQ(empty_band.state, RunState::kInvalid);
  EXPECT_NE(empty_band.reason.find("system.excluded_layers"), std::string::npos) << empty_band.reason;
  EXPECT_EQ(with([](auto& r) { r["summary"]["phi"] = nullptr; }).state, RunState::kInvalid);
  EXPECT_EQ(with([](auto& r) { r["summary"]["termination"] = "no_measurement"; }).state, RunState::kInvalid);
  EXPECT_EQ(MeasurementProblem(ValidSummary()), "");
}

// The engine's no_measurement (exit 1), and a summary that says completed but
// measured nothing (exit 0), both fail the run with the reason; neither is recorded.
TEST(Record, FinishRunFailsARunThatMeasuredNothing) {
  ScratchDir dir;
  const std::string results = dir.path().string();
  RunTask task;
  task.run.id = "ffff";
  const RunPaths paths = PathsFor(results, "ffff");
  nlohmann::json summary = ValidSummary();
  summary["termination"] = "no_measurement";
  summary["message"] = "no measurement: run.strain = 1 ended the run with 2 sample(s)";
  dir.Write("runs/ffff/summary.json", summary.dump());
  FinishedRun engine_said = FinishRun(results, task, 1, 0.0, "fake");
  EXPECT_EQ(engine_said.outcome, RunOutcome::kFailed);
  EXPECT_NE(engine_said.reason.find("no_measurement: no measurement: run.strain = 1"), std::string::npos)
      << engine_said.reason;
  EXPECT_FALSE(std::filesystem::exists(paths.record));
  EXPECT_TRUE(std::filesystem::exists(paths.failed));

  summary = ValidSummary();
  summary["samples"] = 0;
  dir.Write("runs/ffff/summary.json", summary.dump());
  FinishedRun old_engine = FinishRun(results, task, 0, 0.0, "fake");
  EXPECT_EQ(old_engine.outcome, RunOutcome::kFailed);
  EXPECT_NE(old_engine.reason.find("measured nothing"), std::string::npos) << old_engine.reason;
  EXPECT_FALSE(std::filesystem::exists(paths.record));
  EXPECT_NE(InspectRun(results, "ffff").state, RunState::kDone);
}

TEST(Record, SummaryContract) {
  EXPECT_EQ(SummaryProblem(ValidSummary()), "");
  auto s = ValidSummary();
  s["schema"] = "other";
  EXPECT_NE(SummaryProblem(s), "");
  s = ValidSummary();
  s["phi"] = nullptr;  // NaN written by nlohmann
  EXPECT_EQ(SummaryProblem(s), "");
  s["mu"] = "x";
  EXPECT_NE(SummaryProblem(s), "");
}

TEST(Claim, OnlyOneHolder) {
  ScratchDir dir;
  std::string claim = (dir.path() / "runs/x/claim.lock").string();
  ASSERT_TRUE(TryClaim(claim));
  EXPECT_FALSE(TryClaim(claim));
  EXPECT_TRUE(ClaimHolderAlive(claim));
  EXPECT_NE(ReadClaimHolder(claim).find(std::to_string(::getpid())), std::string::npos);
  ReleaseClaim(claim);
  EXPECT_FALSE(ClaimHolderAlive(claim));
  EXPECT_TRUE(TryClaim(claim));
}

TEST(Claim, DeadHolderOnThisHostIsTakenOver) {
  ScratchDir dir;
  std::string claim = dir.Write("claim.lock", "999999 " + HostName() + "\n");
  EXPECT_FALSE(ClaimHolderAlive(claim));
  EXPECT_TRUE(TryClaim(claim));
  EXPECT_NE(ReadClaimHolder(claim).find(std::to_string(::getpid())), std::string::npos);
}

TEST(Claim, HolderOnAnotherHostIsRespected) {
  ScratchDir dir;
  std::string claim = dir.Write("claim.lock", "1 some-other-node\n");
  EXPECT_TRUE(ClaimHolderAlive(claim));
  EXPECT_FALSE(TryClaim(claim));
}

}  // namespace
}  // namespace dst::sweep
