// end_state.h5: the final state of a finished run alone, which a warm start reads
// as it reads run.h5 (docs/run-file.md, "The end state").
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <hdf5.h>

#include "dst/engine/end_state.hpp"
#include "dst/engine/simulation.hpp"
#include "h5.hpp"
#include "packing.hpp"
#include "checkpoint_fields.hpp"
#include "test_util.hpp"

namespace dst {
namespace {

namespace fs = std::filesystem;

// A state with every field set to something of its own: velocities, history,
// counters and the creation labels of a re-sorted run.
RunArchive ArchiveOfAFinishedRun() {
  const RunConfig c = testing::SmallPressureRun(1e-2, 60, 8.0);
  RunArchive a;
  a.provenance = testing::TestProvenance("end");
  a.provenance.git_describe = "the build that ran it";
  a.provenance.author = "A. Author";
  a.provenance.seed = 7;
  a.state = CreateRandomPacking(c);
  SystemState& s = a.state;
  for (int k = 0; k < s.total(); ++k) {
    s.p.vx[k] = 0.1 * k;
    s.p.vy[k] = -0.2 * k;
    s.p.omega[k] = 0.3 * k;
    s.p.id.push_back(s.total() - 1 - k);
  }
  s.v_top = -0.125;
  a.history.i = {0, 1, 2};
  a.history.j = {3, 4, 5};
  a.history.xi_x = {0.01, 0.02, 0.03};
  a.history.xi_y = {-0.01, -0.02, -0.03};
  a.counters.step = 11;
  a.counters.time = 1.5;
  a.counters.strain = 2.5;
  a.counters.next_checkpoint = 3.0;
  a.counters.next_disk_sort = 4.0;
  a.counters.dt = 7.5e-3;
  a.counters.list_builds = 13;
  return a;
}

void ExpectSameEndState(const EndState& a, const EndState& b) {
  testing::ExpectSameCheckpointFields(a, b);
  EXPECT_EQ(b.provenance.resolved_yaml, a.provenance.resolved_yaml);
  EXPECT_EQ(b.provenance.config_hash, a.provenance.config_hash);
  EXPECT_EQ(b.provenance.git_describe, a.provenance.git_describe);
  EXPECT_EQ(b.provenance.command_line, a.provenance.command_line);
  EXPECT_EQ(b.provenance.seed, a.provenance.seed);
  EXPECT_EQ(b.provenance.author, a.provenance.author);
}

TEST(EndState, RoundTripsTheStateAndHistoryExactly) {
  const std::string dir = testing::TempDir("end_state_round_trip");
  const RunArchive a = ArchiveOfAFinishedRun();
  const EndState written = EndStateOf(a);
  WriteEndState(dir + "/end_state.h5", written);
  std::string why;
  ASSERT_TRUE(HoldsEndState(dir + "/end_state.h5", &why)) << why;
  ExpectSameEndState(written, ReadEndState(dir + "/end_state.h5"));
  EXPECT_FALSE(fs::exists(dir + "/end_state.h5.part"));
  // The run file's /checkpoint reads to the same end state.
  WriteRunArchive(dir + "/run.h5", a, /*with_checkpoint=*/true);
  ASSERT_TRUE(HoldsEndState(dir + "/run.h5", &why)) << why;
  ExpectSameEndState(written, ReadEndState(dir + "/run.h5"));
}

// The arrays are chunked, shuffled and deflated: the file is committed with every
// record, and the run file's small arrays are stored plain.
TEST(EndState, ArraysAreShuffledAndDeflated) {
  const std::string path = testing::TempDir("end_state_filters") + "/end_state.h5";
  WriteEndState(path, EndStateOf(ArchiveOfAFinishedRun()));
  h5::Handle file = h5::OpenFileReadOnly(path);
  for (const char* name : {"checkpoint/x", "checkpoint/kind", "checkpoint/history_xi_x"}) {
    const hid_t ds = H5Dopen2(file, name, H5P_DEFAULT);
    ASSERT_GE(ds, 0) << name;
    const hid_t plist = H5Dget_create_plist(ds);
    ASSERT_EQ(H5Pget_nfilters(plist), 2) << name;
    unsigned flags = 0;
    std::size_t n_values = 0;
    EXPECT_EQ(H5Pget_filter2(plist, 0, &flags, &n_values, nullptr, 0, nullptr, nullptr), H5Z_FILTER_SHUFFLE) << name;
    n_values = 0;
    EXPECT_EQ(H5Pget_filter2(plist, 1, &flags, &n_values, nullptr, 0, nullptr, nullptr), H5Z_FILTER_DEFLATE) << name;
    H5Pclose(plist);
    H5Dclose(ds);
  }
  h5::Handle root = h5::OpenGroup(file, "/");
  EXPECT_EQ(h5::ReadAttrString(root, "schema"), kEndStateSchemaName);
  EXPECT_EQ(h5::ReadAttrInt(root, "schema_version"), kEndStateSchemaVersion);
  EXPECT_FALSE(h5::Exists(file, "particles"));  // no trajectory, no observables, no summary
  EXPECT_FALSE(h5::Exists(file, "observables"));
  EXPECT_FALSE(h5::Exists(file, "summary"));
}

// Flips the first byte of text where the file stores it verbatim.
void FlipByteOfText(const std::string& path, const std::string& text) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const std::size_t at = bytes.find(text);
  ASSERT_NE(at, std::string::npos) << text;
  bytes[at] = static_cast<char>(bytes[at] ^ 0x20);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

TEST(EndState, ACorruptOrTruncatedFileIsRefusedNamingIt) {
  const std::string dir = testing::TempDir("end_state_damaged");
  const EndState end = EndStateOf(ArchiveOfAFinishedRun());
  const std::string corrupt = dir + "/corrupt_end_state.h5";
  WriteEndState(corrupt, end);
  FlipByteOfText(corrupt, end.provenance.resolved_yaml);
  std::string why;
  EXPECT_FALSE(HoldsEndState(corrupt, &why));
  EXPECT_NE(why.find("corrupt_end_state.h5: corrupt"), std::string::npos) << why;
  try {
    ReadEndState(corrupt);
    ADD_FAILURE() << "read a corrupt end state";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt_end_state.h5: corrupt"), std::string::npos) << e.what();
  }
  EXPECT_NE(RunFileCorruption(corrupt).find("corrupt"), std::string::npos);

  const std::string truncated = dir + "/truncated_end_state.h5";
  WriteEndState(truncated, end);
  fs::resize_file(truncated, fs::file_size(truncated) / 2);
  EXPECT_FALSE(HoldsEndState(truncated, &why));
  EXPECT_NE(why.find("truncated_end_state.h5"), std::string::npos) << why;
  EXPECT_THROW(ReadEndState(truncated), std::runtime_error);

  // An end state without its checksum is not one this dst wrote.
  const std::string unchecked = dir + "/unchecked_end_state.h5";
  WriteEndState(unchecked, end);
  {
    const hid_t file = H5Fopen(unchecked.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    ASSERT_GE(H5Adelete(file, "content_checksum"), 0);
    H5Fclose(file);
  }
  EXPECT_FALSE(HoldsEndState(unchecked, &why));
  EXPECT_NE(why.find("without its content_checksum"), std::string::npos) << why;

  const std::string junk = dir + "/junk.h5";
  std::ofstream(junk) << "not hdf5";
  EXPECT_FALSE(HoldsEndState(junk, &why));
  EXPECT_NE(why.find("junk.h5"), std::string::npos) << why;
}

// What needs the trajectory and the samples (dst show, export, --continue-from)
// says that an end state is not enough.
TEST(EndState, IsNoRunFile) {
  const std::string path = testing::TempDir("end_state_no_run_file") + "/end_state.h5";
  WriteEndState(path, EndStateOf(ArchiveOfAFinishedRun()));
  std::string why;
  EXPECT_FALSE(IsRunFile(path, &why));
  EXPECT_NE(why.find("an end state"), std::string::npos) << why;
  EXPECT_NE(why.find("needs the run's full run.h5"), std::string::npos) << why;
  try {
    ReadRunArchive(path);
    ADD_FAILURE() << "read an end state as a run file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("end_state.h5: an end state"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadRunSummary(path), std::runtime_error);
}

RunConfig Tiny() { return testing::TinyPressureRun(); }

RunSummary RunInto(const RunConfig& c, const std::string& dir, const std::string& hash) {
  RunOptions o;
  o.output_dir = dir;
  return RunSimulation(c, testing::TestProvenance(hash), o);
}

// A finished run leaves end_state.h5 beside run.h5, holding run.h5's final state;
// a warm start from it is the warm start from run.h5 to the last bit.
TEST(EndState, AWarmStartFromTheEndStateEqualsTheOneFromRunH5) {
  const RunConfig first = Tiny();
  const std::string source = testing::TempDir("end_state_source");
  ASSERT_EQ(RunInto(first, source, "source").termination, Termination::kCompleted);
  ASSERT_TRUE(fs::exists(source + "/run.h5"));
  ASSERT_TRUE(fs::exists(source + "/" + kEndStateFileName));
  EXPECT_FALSE(fs::exists(source + "/end_state.h5.part"));
  ExpectSameEndState(ReadEndState(source + "/run.h5"), ReadEndState(source + "/end_state.h5"));
  EXPECT_LT(fs::file_size(source + "/end_state.h5"), fs::file_size(source + "/run.h5") / 2);

  RunConfig next = first;
  next.control.J = 1e-2;
  next.initial.from = source + "/run.h5";
  const std::string from_run_file = testing::TempDir("end_state_from_run_h5");
  const RunSummary a = RunInto(next, from_run_file, "next");
  ASSERT_EQ(a.termination, Termination::kCompleted) << a.message;
  next.initial.from = source + "/end_state.h5";
  const std::string from_end_state = testing::TempDir("end_state_from_end_state");
  const RunSummary b = RunInto(next, from_end_state, "next");
  ASSERT_EQ(b.termination, Termination::kCompleted) << b.message;
  testing::ExpectSameSummary(a, b);
  ExpectSameEndState(ReadEndState(from_run_file + "/end_state.h5"), ReadEndState(from_end_state + "/end_state.h5"));

  // Its source moved away, the end state alone still warm-starts the run.
  fs::remove(source + "/run.h5");
  const std::string without_run_file = testing::TempDir("end_state_alone");
  const RunSummary c = RunInto(next, without_run_file, "next");
  testing::ExpectSameSummary(a, c);
}

// A run killed after publishing run.h5 but before its end state (the window
// reliability.kill_resume once hit): running it again finds it finished, computes
// nothing, and completes the hand-over: the same end state, no stale checkpoint.
TEST(EndState, AFinishedRunFoundAgainWritesItsMissingEndState) {
  const RunConfig c = Tiny();
  const std::string dir = testing::TempDir("end_state_missing");
  const RunSummary a = RunInto(c, dir, "missing");
  ASSERT_EQ(a.termination, Termination::kCompleted) << a.message;
  const EndState written = ReadEndState(dir + "/" + kEndStateFileName);
  fs::remove(dir + "/" + kEndStateFileName);
  fs::copy_file(dir + "/run.h5", dir + "/checkpoint.h5");  // stands for the one not yet removed
  const auto stamp = fs::last_write_time(dir + "/run.h5");

  const RunSummary b = RunInto(c, dir, "missing");
  testing::ExpectSameSummary(a, b);
  EXPECT_EQ(stamp, fs::last_write_time(dir + "/run.h5"));  // not run again
  ASSERT_TRUE(fs::exists(dir + "/" + kEndStateFileName));
  ExpectSameEndState(written, ReadEndState(dir + "/" + kEndStateFileName));
  EXPECT_FALSE(fs::exists(dir + "/checkpoint.h5"));
}

// A finished run file of an older dst (no /checkpoint group, no checksum) found
// again: its summary stands, as before end states existed; no end state is made up.
TEST(EndState, AFinishedRunFileWithoutCheckpointStillReturnsItsSummary) {
  const RunConfig c = Tiny();
  const std::string dir = testing::TempDir("end_state_old_run_file");
  const RunSummary a = RunInto(c, dir, "old");
  ASSERT_EQ(a.termination, Termination::kCompleted) << a.message;
  fs::remove(dir + "/" + kEndStateFileName);
  {
    const hid_t file = H5Fopen((dir + "/run.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    EXPECT_GE(H5Ldelete(file, "checkpoint", H5P_DEFAULT), 0);
    EXPECT_GE(H5Adelete(file, "content_checksum"), 0);
    H5Fclose(file);
  }
  ASSERT_FALSE(HoldsEndState(dir + "/run.h5", nullptr));

  const RunSummary b = RunInto(c, dir, "old");
  testing::ExpectSameSummary(a, b);
  EXPECT_FALSE(fs::exists(dir + "/" + kEndStateFileName));
}

// A run that measured nothing writes neither run.h5 nor an end state: no warm
// start can start from it.
TEST(EndState, ARunWithoutResultLeavesNone) {
  RunConfig c = Tiny();
  c.run.transient = 0.95;  // samples every 0.02 to strain 1: two after the transient
  const std::string dir = testing::TempDir("end_state_none");
  const RunSummary s = RunInto(c, dir, "none");
  ASSERT_EQ(s.termination, Termination::kNoMeasurement) << s.message;
  EXPECT_FALSE(fs::exists(dir + "/run.h5"));
  EXPECT_FALSE(fs::exists(dir + "/" + kEndStateFileName));
}

}  // namespace
}  // namespace dst
