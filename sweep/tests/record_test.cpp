#include "dst/sweep/record.hpp"

#include <unistd.h>

#include <gtest/gtest.h>

#include "dst/sweep/claim.hpp"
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
