// Going on from a finished run (RunOptions::continue_from): the continued run has
// the bits of a straight run of its configuration, or is not made.
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "dst/engine/end_state.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/engine/simulation.hpp"
#include "test_util.hpp"

namespace dst {
namespace {

// A short pressure run that checkpoints every 0.25 strain; its shear length is
// `strain`.
RunConfig Shearing(double strain) { return testing::CheckpointingRun(strain, 0.3); }

RunSummary RunIn(const RunConfig& c, const std::string& hash, const std::string& dir,
                 std::optional<Continuation> from = std::nullopt) {
  RunOptions o;
  o.output_dir = dir;
  o.continue_from = std::move(from);
  return RunSimulation(c, testing::TestProvenance(hash), o);
}

void ExpectSameArchive(const std::string& a_path, const std::string& b_path) {
  const RunArchive a = ReadRunArchive(a_path), b = ReadRunArchive(b_path);
  EXPECT_EQ(a.series.step, b.series.step);
  EXPECT_EQ(a.series.strain, b.series.strain);
  EXPECT_EQ(a.series.values, b.series.values);
  EXPECT_EQ(a.state.p.x, b.state.p.x);
  EXPECT_EQ(a.state.p.y, b.state.p.y);
  EXPECT_EQ(a.state.y_top, b.state.y_top);
  EXPECT_EQ(a.history.xi_x, b.history.xi_x);
  ASSERT_EQ(a.snapshots.size(), b.snapshots.size());
  for (std::size_t k = 0; k < a.snapshots.size(); ++k) {
    EXPECT_EQ(a.snapshots[k].step, b.snapshots[k].step) << k;
    EXPECT_EQ(a.snapshots[k].x, b.snapshots[k].x) << k;
  }
  EXPECT_EQ(a.counters.step, b.counters.step);
  EXPECT_EQ(a.counters.list_builds, b.counters.list_builds);
}

struct ThreeRuns {
  RunSummary short_run, straight, continued;
  std::string straight_file, continued_file;
};

// A `shorter`-strain run, then a 2-strain run straight and one going on from it.
ThreeRuns StraightAndContinued(double shorter_strain, const std::string& name) {
  const RunConfig shorter = Shearing(shorter_strain), longer = Shearing(2.0);
  const std::string short_dir = testing::TempDir(name + "_short"), straight_dir = testing::TempDir(name + "_straight"),
                    continued_dir = testing::TempDir(name + "_continued");
  ThreeRuns r;
  r.short_run = RunIn(shorter, "short", short_dir);
  EXPECT_EQ(r.short_run.termination, Termination::kCompleted);
  r.straight = RunIn(longer, "long", straight_dir);
  r.continued = RunIn(longer, "long", continued_dir, Continuation{short_dir + "/run.h5", shorter, "short"});
  r.straight_file = straight_dir + "/run.h5";
  r.continued_file = continued_dir + "/run.h5";
  return r;
}

TEST(Continuation, GoingOnFromAFinishedRunEqualsAStraightRun) {
  const ThreeRuns r = StraightAndContinued(1.0, "continue");
  ASSERT_EQ(r.straight.termination, Termination::kCompleted) << r.straight.message;
  ASSERT_EQ(r.continued.termination, Termination::kCompleted) << r.continued.message;
  // It went on (from the short run's end) rather than starting again, and its cost
  // includes the whole of the short run's.
  EXPECT_GE(r.continued.continued_from_strain, 1.0);
  EXPECT_GE(r.continued.cpu_seconds, r.short_run.cpu_seconds);
  testing::ExpectSameSummary(r.straight, r.continued);
  ExpectSameArchive(r.straight_file, r.continued_file);
  EXPECT_EQ(ReadRunArchive(r.continued_file).provenance.config_hash, "long");
}

TEST(Continuation, ASourceThatEndedBetweenCheckpointsStartsFromScratchWithTheSameBits) {
  // 1.1 strain ends past the checkpoint at 1.0 and before the one at 1.25.
  const ThreeRuns r = StraightAndContinued(1.1, "between");
  EXPECT_LT(r.continued.continued_from_strain, 0.0);  // started from scratch
  testing::ExpectSameSummary(r.straight, r.continued);
  ExpectSameArchive(r.straight_file, r.continued_file);
}

// A source that stopped on its error target before its cap: a straight run of a
// longer cap stops at the same step (the target test reads the samples, not the
// cap), so the continued run is the source under its own provenance and shears no
// further. The loose constant-volume run of Simulation.TargetStop*, capped at 200
// and 400 strain, both checkpointing and testing every 5.
TEST(Continuation, ASourceThatStoppedOnItsTargetIsTheLongerRunAsItStands) {
  RunConfig shorter = testing::LooseVolumeTargetRun();
  shorter.run.checkpoint_every = 5.0;
  RunConfig longer = shorter;
  longer.run.max_time = 4000.0;
  ASSERT_EQ(ContinuationProblem(shorter, longer), "");
  const std::string short_dir = testing::TempDir("target_short"), straight_dir = testing::TempDir("target_straight"),
                    continued_dir = testing::TempDir("target_continued");
  const RunSummary source = RunIn(shorter, "short", short_dir);
  ASSERT_EQ(source.termination, Termination::kTargetErrorReached) << source.message;
  ASSERT_LT(source.strain, 190.0);  // well before its cap
  const RunSummary straight = RunIn(longer, "long", straight_dir);
  const RunSummary continued =
      RunIn(longer, "long", continued_dir, Continuation{short_dir + "/run.h5", shorter, "short"});
  ASSERT_EQ(straight.termination, Termination::kTargetErrorReached) << straight.message;
  EXPECT_EQ(straight.strain, source.strain);
  EXPECT_EQ(continued.continued_from_strain, source.strain);
  EXPECT_EQ(continued.message, straight.message);
  testing::ExpectSameSummary(straight, continued);
  ExpectSameArchive(straight_dir + "/run.h5", continued_dir + "/run.h5");
  EXPECT_EQ(ReadRunArchive(continued_dir + "/run.h5").provenance.config_hash, "long");
  // Its cost is the source's whole cost (its summary's, not its last checkpoint's).
  EXPECT_GE(continued.cpu_seconds, source.cpu_seconds);
  // Its end state is written as a straight run's, for warm starts from it.
  EXPECT_TRUE(std::filesystem::exists(continued_dir + "/" + kEndStateFileName));
}

TEST(Continuation, OnlyTheStoppingKeysMayDifferAndTheShearMustGrow) {
  const RunConfig base = Shearing(1.0);
  EXPECT_EQ(ContinuationProblem(base, Shearing(2.0)), "");
  RunConfig by_time = Shearing(50.0);
  by_time.run.max_time = 100.0;  // 2 strain at J = 0.02
  EXPECT_EQ(ContinuationProblem(base, by_time), "");

  RunConfig other = Shearing(2.0);
  other.friction.fcl = 0.3;
  EXPECT_NE(ContinuationProblem(base, other).find("friction"), std::string::npos);
  other = Shearing(2.0);
  other.run.target_rel_error = 0.03;
  EXPECT_NE(ContinuationProblem(base, other).find("run.target_rel_error is 0 there, 0.03 here"), std::string::npos)
      << ContinuationProblem(base, other);
  EXPECT_NE(ContinuationProblem(Shearing(2.0), base).find("no more than"), std::string::npos);
  // 200 strain checkpoints every 2 (1 % of the shear), not every 0.25.
  EXPECT_NE(ContinuationProblem(base, Shearing(200.0)).find("checkpoint interval"), std::string::npos);
}

TEST(Continuation, AWrongOrUnfinishedSourceIsRefusedNamingIt) {
  const RunConfig shorter = Shearing(0.5), longer = Shearing(1.0);
  const std::string short_dir = testing::TempDir("refused_short");
  ASSERT_EQ(RunIn(shorter, "short", short_dir).termination, Termination::kCompleted);
  try {
    RunIn(longer, "long", testing::TempDir("refused_hash"), Continuation{short_dir + "/run.h5", shorter, "other"});
    FAIL() << "a run.h5 of another configuration was continued";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("made by configuration short, not other"), std::string::npos) << e.what();
  }
  RunConfig other = longer;
  other.system.seed = 8;
  EXPECT_THROW(RunIn(other, "seed8", testing::TempDir("refused_seed"), Continuation{short_dir + "/run.h5", shorter, "short"}),
               std::invalid_argument);
}

}  // namespace
}  // namespace dst
