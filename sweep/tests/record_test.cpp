#include "dst/sweep/record.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "claim.hpp"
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

// A failed run without a summary is reported with its own error, the last line
// its engine wrote to the log in this attempt, not "summary.json missing".
TEST(Record, AFailedRunQuotesItsOwnError) {
  ScratchDir dir;
  const std::string results = dir.path().string();
  RunTask task;
  task.run.id = "f00d";
  dir.Write("runs/f00d/log.txt",
            "# dst make 2026-01-01T00:00:00Z dst run a -o b (old attempt)\n"
            "dst run: an older attempt's error\n"
            "# dst make 2026-01-02T00:00:00Z dst run a -o b (new attempt)\n"
            "shear strain 0.1\n"
            "dst: error: initial.from: /x/run.h5: corrupt: its contents give checksum fnv1a64:1\n");
  const FinishedRun failed = FinishRun(results, task, 1, 0.0, "fake");
  EXPECT_EQ(failed.outcome, RunOutcome::kFailed);
  EXPECT_NE(failed.reason.find("exit code 1: dst: error: initial.from: /x/run.h5: corrupt"), std::string::npos)
      << failed.reason;
  EXPECT_EQ(failed.reason.find("summary.json missing"), std::string::npos) << failed.reason;
  EXPECT_NE(InspectRun(results, "f00d").reason.find("corrupt"), std::string::npos);

  dir.Write("runs/f00d/log.txt", "# dst make 2026-01-02T00:00:00Z dst run a -o b (new attempt)\n");
  EXPECT_NE(FinishRun(results, task, 1, 0.0, "fake").reason.find("summary.json missing"), std::string::npos);
}

// A record, a failed.json or a claim that is not a regular file makes its run
// invalid, with the path, without blocking (a FIFO) or reading without end (a
// device); other runs are unaffected.
TEST(Record, RecordsThatAreNotRegularFilesAreRejectedWithTheirPath) {
  ScratchDir dir;
  const std::string results = dir.path().string();
  WriteRecord(results, Input("aaaa"));
  const RunPaths p = PathsFor(results, "aaaa");
  const auto expect_invalid = [&](const std::string& path, const std::string& kind) {
    const RunStatus s = InspectRun(results, "aaaa");
    EXPECT_EQ(s.state, RunState::kInvalid) << s.reason;
    EXPECT_NE(s.reason.find(path), std::string::npos) << s.reason;
    EXPECT_NE(s.reason.find(kind), std::string::npos) << s.reason;
    EXPECT_THROW(ReadFileText(path), std::runtime_error);
  };
  std::filesystem::remove(p.record);
  std::filesystem::create_directory(p.record);
  expect_invalid(p.record, "a directory");
  std::filesystem::remove(p.record);
  ASSERT_EQ(::mkfifo(p.record.c_str(), 0600), 0);
  expect_invalid(p.record, "a FIFO");
  std::filesystem::remove(p.record);
  std::filesystem::create_symlink("/dev/zero", p.record);
  expect_invalid(p.record, "a character device");
  std::filesystem::remove(p.record);
  std::filesystem::create_symlink(p.dir + "/nowhere", p.record);
  expect_invalid(p.record, "link to nothing");
  std::filesystem::remove(p.record);
  ASSERT_EQ(::mkfifo(p.failed.c_str(), 0600), 0);
  expect_invalid(p.failed, "a FIFO");
  WriteRecord(results, Input("bbbb"));
  EXPECT_EQ(InspectRun(results, "bbbb").state, RunState::kDone);
}

// A valid record beside a run.h5 that fails its check (here: not HDF5 at all,
// or a directory) is not done: the run is redone, never trusted.
TEST(Record, ADamagedRunH5MakesAFinishedRunNotDone) {
  ScratchDir dir;
  const std::string results = dir.path().string();
  WriteRecord(results, Input("aaaa"));
  dir.Write("runs/aaaa/run.h5", "\x89HDF\r\n\x1a\n truncated");
  RunStatus s = InspectRun(results, "aaaa");
  EXPECT_EQ(s.state, RunState::kInvalid);
  EXPECT_NE(s.reason.find("run.h5"), std::string::npos) << s.reason;
  std::filesystem::remove(PathsFor(results, "aaaa").run_h5);
  std::filesystem::create_directory(PathsFor(results, "aaaa").run_h5);
  s = InspectRun(results, "aaaa");
  EXPECT_EQ(s.state, RunState::kInvalid);
  EXPECT_NE(s.reason.find("not a regular file"), std::string::npos) << s.reason;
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

std::string FirstLine(const std::string& path) {
  const std::string text = ReadFileText(path).value_or("");
  return text.substr(0, text.find('\n'));
}

void Age(const std::string& path, int seconds) {
  std::filesystem::last_write_time(path, std::filesystem::last_write_time(path) - std::chrono::seconds(seconds));
}

TEST(Claim, RecordsPidHostBootIdAndStartTime) {
  ScratchDir dir;
  const std::string claim = (dir.path() / "runs/x/claim.lock").string();
  ASSERT_TRUE(TryClaim(claim));
  const long long start = ProcessStartTicks(::getpid());
  ASSERT_GT(start, 0);
  ASSERT_FALSE(BootId().empty());
  EXPECT_EQ(FirstLine(claim), fmt::format("{} {} {} {}", ::getpid(), HostName(), BootId(), start));
  const ClaimLiveness alive = InspectClaim(claim);
  EXPECT_TRUE(alive.alive);
  EXPECT_NE(alive.why.find("started at tick " + std::to_string(start) + " as the claim records"), std::string::npos)
      << alive.why;
  EXPECT_NE(ReadClaimHolder(claim).find("believed alive"), std::string::npos) << ReadClaimHolder(claim);
}

// A claim naming a live pid that started at another time (the pid was reused:
// a container restart), or written before this host last booted, is stale.
TEST(Claim, ReusedPidAndEarlierBootAreStale) {
  ScratchDir dir;
  const long long start = ProcessStartTicks(::getpid());
  const std::string reused =
      dir.Write("a.lock", fmt::format("{} {} {} {}\n", ::getpid(), HostName(), BootId(), start + 1));
  EXPECT_FALSE(ClaimHolderAlive(reused));
  EXPECT_NE(InspectClaim(reused).why.find("now belongs to another process"), std::string::npos);
  ::testing::internal::CaptureStderr();
  EXPECT_TRUE(TryClaim(reused));
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("warning: taking over the stale claim"), std::string::npos);
  const std::string rebooted =
      dir.Write("b.lock", fmt::format("{} {} 00000000-0000-0000-0000-000000000000 {}\n", ::getpid(), HostName(), start));
  EXPECT_FALSE(ClaimHolderAlive(rebooted));
  EXPECT_NE(InspectClaim(rebooted).why.find("rebooted"), std::string::npos);
  // The engine keeps a claim alive after its dst make died, checked the same way.
  const std::string orphan = dir.Write(
      "c.lock", fmt::format("999999 {} {} 5\nworker {} {}\n", HostName(), BootId(), ::getpid(), start));
  EXPECT_TRUE(ClaimHolderAlive(orphan));
  EXPECT_NE(InspectClaim(orphan).why.find("but its engine pid"), std::string::npos) << InspectClaim(orphan).why;
  const std::string orphan_reused = dir.Write(
      "d.lock", fmt::format("999999 {} {} 5\nworker {} {}\n", HostName(), BootId(), ::getpid(), start + 1));
  EXPECT_FALSE(ClaimHolderAlive(orphan_reused));
}

// An empty or unparseable claim is being written for a moment; older than a few
// seconds it is what a failed write left, and it is taken over with a warning.
TEST(Claim, EmptyOrGarbledClaimIsStaleAfterAFewSeconds) {
  ScratchDir dir;
  for (const char* text : {"", "garbage\n", "12x host\n", "12 host boot\n"}) {
    const std::string claim = dir.Write("claim.lock", text);
    EXPECT_TRUE(ClaimHolderAlive(claim)) << "fresh: " << text;
    EXPECT_FALSE(TryClaim(claim)) << text;
    Age(claim, 60);
    EXPECT_FALSE(ClaimHolderAlive(claim)) << text;
    EXPECT_NE(ReadClaimHolder(claim).find("stale: empty or unreadable for"), std::string::npos)
        << ReadClaimHolder(claim);
    ::testing::internal::CaptureStderr();
    EXPECT_TRUE(TryClaim(claim)) << text;
    EXPECT_NE(::testing::internal::GetCapturedStderr().find("taking over the stale claim"), std::string::npos);
    EXPECT_NE(FirstLine(claim).find(std::to_string(::getpid())), std::string::npos);
    ReleaseClaim(claim);
  }
}

// A claim write that fails (here: a file size limit of 0, as a full disk) leaves
// no file behind and says why. In a child process, so the limit stays there.
TEST(Claim, FailedClaimWriteRemovesItsFile) {
  ScratchDir dir;
  const std::string claim = (dir.path() / "claim.lock").string();
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit none{0, 0};
    ::setrlimit(RLIMIT_FSIZE, &none);
    int code = 1;
    try {
      TryClaim(claim);
      code = 2;  // claimed despite the failed write
    } catch (const std::runtime_error& e) {
      code = std::string(e.what()).find("cannot write the claim " + claim) == 0 ? 0 : 3;
    }
    ::_exit(code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_FALSE(std::filesystem::exists(claim));
}

}  // namespace
}  // namespace dst::sweep
