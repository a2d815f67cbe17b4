// Going on from a finished run (RunOptions::continue_from): the continued run has
// the bits of a straight run of its configuration, or is not made.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "dst/engine/run_file.hpp"
#include "dst/engine/simulation.hpp"
#include "test_util.hpp"

namespace dst {
namespace {

// A short pressure run that checkpoints every 0.25 strain; its shear length is
// `strain`.
RunConfig Shearing(double strain) {
  RunConfig c = testing::SmallPressureRun(2e-2, 120, 12.0);
  c.run.strain = strain;
  c.run.settle_strain = 0.2;
  c.run.settle_time = 200.0;
  c.run.transient = 0.2;
  c.run.sample_every = 0.02;
  c.run.checkpoint_every = 0.25;
  c.output.snapshot_every = 0.3;
  return c;
}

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

TEST(Continuation, GoingOnFromAFinishedRunEqualsAStraightRun) {
  const RunConfig shorter = Shearing(1.0), longer = Shearing(2.0);
  const std::string short_dir = testing::TempDir("continue_short"), straight_dir = testing::TempDir("continue_straight"),
                    continued_dir = testing::TempDir("continue_continued");
  ASSERT_EQ(RunIn(shorter, "short", short_dir).termination, Termination::kCompleted);
  const RunSummary straight = RunIn(longer, "long", straight_dir);
  ASSERT_EQ(straight.termination, Termination::kCompleted) << straight.message;
  const RunSummary continued =
      RunIn(longer, "long", continued_dir, Continuation{short_dir + "/run.h5", shorter, "short"});
  ASSERT_EQ(continued.termination, Termination::kCompleted) << continued.message;
  testing::ExpectSameSummary(straight, continued);
  ExpectSameArchive(straight_dir + "/run.h5", continued_dir + "/run.h5");
  // It went on rather than starting again: its compaction is the short run's.
  EXPECT_EQ(ReadRunArchive(continued_dir + "/run.h5").provenance.config_hash, "long");
}

TEST(Continuation, ASourceThatEndedBetweenCheckpointsStartsFromScratchWithTheSameBits) {
  // 1.1 strain ends past the checkpoint at 1.0 and before the one at 1.25.
  const RunConfig shorter = Shearing(1.1), longer = Shearing(2.0);
  const std::string short_dir = testing::TempDir("between_short"), straight_dir = testing::TempDir("between_straight"),
                    continued_dir = testing::TempDir("between_continued");
  ASSERT_EQ(RunIn(shorter, "short", short_dir).termination, Termination::kCompleted);
  const RunSummary straight = RunIn(longer, "long", straight_dir);
  const RunSummary continued =
      RunIn(longer, "long", continued_dir, Continuation{short_dir + "/run.h5", shorter, "short"});
  testing::ExpectSameSummary(straight, continued);
  ExpectSameArchive(straight_dir + "/run.h5", continued_dir + "/run.h5");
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
