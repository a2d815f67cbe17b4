// Checkpoint I/O: what a resume reads back, and every /checkpoint field round trips.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "checkpoint.hpp"
#include "h5.hpp"
#include "packing.hpp"
#include "sampler.hpp"
#include "checkpoint_fields.hpp"
#include "test_util.hpp"

namespace dst {
namespace {

RunArchive SmallArchive(const std::string& hash) {
  const RunConfig c = testing::SmallPressureRun(1e-2, 60, 8.0);
  RunArchive a;
  a.provenance.config_hash = hash;
  a.provenance.resolved_yaml = "test: " + hash + "\n";
  a.provenance.command_line = "first session";
  a.provenance.git_describe = "old build";
  a.state = CreateRandomPacking(c);
  a.series.step = {0, 1};
  a.series.time = {0.0, 1.0};
  a.series.strain = {0.0, 0.01};
  a.series.values["phi"] = {0.8, 0.81};  // a build that sampled phi alone
  a.velocity_profile_sum = {1.0, 2.0};
  a.velocity_profile_count = {1.0, 1.0};
  return a;
}

// The profile's blocks come back from a checkpoint as written: a resumed run goes on
// adding to them, and its measured-window profile covers both sessions.
TEST(Checkpoint, VelocityProfileBlocksRoundTrip) {
  const std::string path = testing::TempDir("checkpoint_profile_blocks") + "/checkpoint.h5";
  RunArchive a = SmallArchive("h");
  a.velocity_profile_blocks.first_sample = {0, 10};
  a.velocity_profile_blocks.sum = {0.5, 1.5, -2.0, 3.25};
  a.velocity_profile_blocks.count = {10.0, 20.0, 30.0, 40.0};
  NeighborList list(0.3);
  list.Build(a.state);
  WriteCheckpointFile(path, &a, list);
  const RunArchive b = ReadRunArchive(path);
  EXPECT_EQ(b.velocity_profile_blocks.first_sample, a.velocity_profile_blocks.first_sample);
  EXPECT_EQ(b.velocity_profile_blocks.sum, a.velocity_profile_blocks.sum);
  EXPECT_EQ(b.velocity_profile_blocks.count, a.velocity_profile_blocks.count);
  EXPECT_EQ(b.velocity_profile_sum, a.velocity_profile_sum);
}

TEST(Checkpoint, NoFileNothingToResume) {
  EXPECT_FALSE(ReadCheckpointToResume(testing::TempDir("no_checkpoint") + "/checkpoint.h5", Provenance{}));
}

TEST(Checkpoint, ResumeKeepsThisSessionsProvenanceAndFillsMissingObservables) {
  const std::string path = testing::TempDir("checkpoint_resume") + "/checkpoint.h5";
  RunArchive a = SmallArchive("h");
  a.summary.eta.value = 3.0;
  a.has_summary = true;
  NeighborList list(0.3);
  list.Build(a.state);
  WriteCheckpointFile(path, &a, list);
  EXPECT_EQ(a.history.i, list.pi);  // the list's history went into the archive

  Provenance now;
  now.config_hash = "h";
  now.command_line = "second session";
  now.git_describe = "new build";
  now.author = "second author";
  const std::optional<RunArchive> back = ReadCheckpointToResume(path, now);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->provenance.command_line, "second session");
  EXPECT_EQ(back->provenance.git_describe, "new build");
  EXPECT_EQ(back->provenance.author, "second author");  // who continues the run
  EXPECT_EQ(back->provenance.resolved_yaml, "test: h\n");
  EXPECT_FALSE(back->has_summary);
  EXPECT_EQ(back->state.p.x, a.state.p.x);
  EXPECT_EQ(back->series.values.at("phi"), a.series.values.at("phi"));
  for (const char* name : kObservables) {
    ASSERT_EQ(back->series.values.at(name).size(), 2u) << name;
    if (std::string(name) != "phi") {
      EXPECT_TRUE(std::isnan(back->series.values.at(name)[0])) << name;
    }
  }

  now.config_hash = "other";
  EXPECT_THROW(ReadCheckpointToResume(path, now), std::runtime_error);
  EXPECT_TRUE(std::filesystem::exists(path));
}

// Every field of /checkpoint reads back as written (the one field list in
// run_file.cpp writes and reads them all).
TEST(Checkpoint, EveryFieldRoundTrips) {
  const std::string path = testing::TempDir("checkpoint_fields") + "/checkpoint.h5";
  RunArchive a = SmallArchive("f");
  SystemState& s = a.state;
  for (int k = 0; k < s.total(); ++k) {
    s.p.vx[k] = 0.1 * k;
    s.p.vy[k] = -0.2 * k;
    s.p.omega[k] = 0.3 * k;
  }
  s.v_top = -0.125;
  a.history.i = {0, 1, 2};
  a.history.j = {3, 4, 5};
  a.history.xi_x = {0.01, 0.02, 0.03};
  a.history.xi_y = {-0.01, -0.02, -0.03};
  LoopCounters& c = a.counters;
  c.step = 11;
  c.compaction_steps = 12;
  c.time = 1.5;
  c.strain = 2.5;
  c.next_sample = 3.5;
  c.next_snapshot = 4.5;
  c.next_checkpoint = 5.5;
  c.next_target_check = 6.5;
  c.dt = 7.5e-3;
  c.wall_seconds = 8.5;
  c.cpu_seconds = 9.5;
  c.list_builds = 13;
  WriteRunArchive(path, a, /*with_checkpoint=*/true);
  const RunArchive b = ReadRunArchive(path);
  testing::ExpectSameCheckpointFields(a, b);
}

// Two frames of the box: the gap each snapshot had (it moves under pressure control).
RunArchive ArchiveWithTwoFrames() {
  RunArchive a = SmallArchive("frames");
  a.provenance.author = "A. Author";
  for (int frame = 0; frame < 2; ++frame) {
    Snapshot sn;
    sn.step = 10 * frame;
    sn.time = 0.5 * frame;
    sn.strain = 0.1 * frame;
    sn.gap = a.state.gap() + 0.25 * frame;
    sn.x = a.state.p.x;
    sn.y = a.state.p.y;
    for (int k = a.state.first_top(); k < a.state.total(); ++k) sn.y[k] += 0.25 * frame;  // the top row moved
    sn.theta = a.state.p.theta;
    sn.frictional_contacts.assign(a.state.total(), 0);
    a.snapshots.push_back(sn);
  }
  return a;
}

TEST(RunFile, BoxIsATimeSeriesOfTheSnapshotsAndTheAuthorIsWritten) {
  const std::string path = testing::TempDir("run_file_box") + "/run.h5";
  const RunArchive a = ArchiveWithTwoFrames();
  WriteRunArchive(path, a, /*with_checkpoint=*/true);
  const RunArchive b = ReadRunArchive(path);
  ASSERT_EQ(b.snapshots.size(), 2u);
  EXPECT_EQ(b.snapshots[0].gap, a.snapshots[0].gap);
  EXPECT_EQ(b.snapshots[1].gap, a.snapshots[1].gap);
  EXPECT_NE(b.snapshots[0].gap, b.snapshots[1].gap);
  EXPECT_EQ(b.provenance.author, "A. Author");
  h5::Handle file = h5::OpenFileReadOnly(path);
  EXPECT_TRUE(h5::IsGroup(file, "particles/all/box/edges"));
  EXPECT_TRUE(h5::IsGroup(file, "particles/walls/box/edges"));
  h5::Handle author = h5::OpenGroup(file, "h5md/author");
  EXPECT_EQ(h5::ReadAttrString(author, "name"), "A. Author");
}

TEST(RunFile, AWriterNotToldTheAuthorSaysUnknown) {
  const std::string path = testing::TempDir("run_file_no_author") + "/run.h5";
  RunArchive a = ArchiveWithTwoFrames();
  a.provenance.author.clear();
  WriteRunArchive(path, a, /*with_checkpoint=*/true);
  h5::Handle file = h5::OpenFileReadOnly(path);
  h5::Handle author = h5::OpenGroup(file, "h5md/author");
  EXPECT_EQ(h5::ReadAttrString(author, "name"), "unknown");
}

// A file of a build before the box was a time series (box/edges the final [Lx, h],
// no checksum either) still reads, each snapshot's gap from its wall rows.
TEST(RunFile, OlderFileWithAFixedBoxReadsGapsFromTheWallRows) {
  const std::string path = testing::TempDir("run_file_old_box") + "/run.h5";
  const RunArchive a = ArchiveWithTwoFrames();
  WriteRunArchive(path, a, /*with_checkpoint=*/true);
  {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    ASSERT_GE(H5Adelete(file, "content_checksum"), 0);
    ASSERT_GE(H5Ldelete(file, "particles/all/box/edges", H5P_DEFAULT), 0);
    {
      h5::Handle box = h5::OpenGroup(file, "particles/all/box");
      h5::WriteDoubles(box, "edges", {a.state.lx, a.state.gap()});
    }
    H5Fclose(file);
  }
  const RunArchive b = ReadRunArchive(path);
  ASSERT_EQ(b.snapshots.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) EXPECT_NEAR(b.snapshots[k].gap, a.snapshots[k].gap, 1e-12) << k;
}

TEST(SessionClock, BankMovesTheSessionIntoTheCounters) {
  SessionClock clock;
  LoopCounters c;
  c.wall_seconds = 100.0;
  c.cpu_seconds = 50.0;
  EXPECT_GE(clock.WallSeconds(c), 100.0);
  clock.Bank(&c);
  EXPECT_GE(c.wall_seconds, 100.0);
  EXPECT_GE(c.cpu_seconds, 50.0);
  EXPECT_GE(clock.WallSeconds(c), c.wall_seconds);
}

}  // namespace
}  // namespace dst
