#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <fmt/format.h>
#include <hdf5.h>
#include <sys/stat.h>

#include <iterator>

#include "dst/engine/run_file.hpp"
#include "dst/engine/simulation.hpp"
#include "dst/engine/dynamics.hpp"
#include "dst/engine/neighbor_list.hpp"
#include "packing.hpp"
#include "dst/engine/step_benchmark.hpp"
#include "test_util.hpp"

namespace dst {
namespace {

RunConfig Tiny() { return testing::TinyPressureRun(); }

// One fresh run of c in its own temporary folder (the Stability cases).
RunSummary RunFresh(const RunConfig& c, const std::string& name) {
  RunOptions o;
  o.output_dir = testing::TempDir(name);
  return RunSimulation(c, testing::TestProvenance(name), o);
}

TEST(Simulation, SameSeedSameResultOtherSeedOther) {
  RunConfig c = Tiny();
  RunOptions o1, o2, o3;
  o1.output_dir = testing::TempDir("seed1");
  o2.output_dir = testing::TempDir("seed2");
  o3.output_dir = testing::TempDir("seed3");
  const RunSummary a = RunSimulation(c, testing::TestProvenance("a"), o1);
  const RunSummary b = RunSimulation(c, testing::TestProvenance("a"), o2);
  testing::ExpectSameSummary(a, b);
  c.system.seed = 99;
  const RunSummary d = RunSimulation(c, testing::TestProvenance("d"), o3);
  EXPECT_NE(a.eta.value, d.eta.value);
}

// run.target_rel_error stops only on converged errors below both targets after
// run.min_measure_time; run.max_time caps the run in time (eta0/P) whatever the strain.
TEST(Simulation, TargetStopWaitsForConvergedErrorsAndMinMeasureTime) {
  RunConfig c = testing::LooseVolumeTargetRun();
  c.run.checkpoint_every = 1.0;
  RunOptions o;
  o.output_dir = testing::TempDir("target_stop");
  const RunSummary s = RunSimulation(c, testing::TestProvenance("target"), o);
  ASSERT_EQ(s.termination, Termination::kTargetErrorReached)
      << s.message << " eta " << s.eta.value << " +- " << s.eta.err << (s.eta.converged ? " c" : " nc") << " phi "
      << s.phi.value << " +- " << s.phi.err << (s.phi.converged ? " c" : " nc") << " t " << s.measured_time;
  EXPECT_GE(s.measured_time, c.run.min_measure_time);
  EXPECT_NEAR(s.measured_time, (s.strain - s.transient_strain) / s.gammadot, 1e-9);
  EXPECT_TRUE(s.eta.converged);
  EXPECT_TRUE(s.phi.converged);
  EXPECT_LT(s.eta.err, 0.1 * s.eta.value);
  EXPECT_LT(s.phi.err, 0.01);

  // A pressure-controlled run with phi's error still rising is not stopped by the
  // target; run.max_time ends it.
  RunConfig capped = testing::SmallPressureRun(0.1);
  capped.run.strain = 1000.0;
  capped.run.target_rel_error = 0.5;
  capped.run.target_phi_error = 0.05;
  capped.run.min_measure_time = 0.0;
  capped.run.max_time = 40.0;  // 4 strain at J = 0.1, far below run.strain
  capped.run.settle_time = 300.0;  // drained, so the undrained shear starts near its gap
  RunOptions o2;
  o2.output_dir = testing::TempDir("max_time");
  const RunSummary t = RunSimulation(capped, testing::TestProvenance("max_time"), o2);
  EXPECT_EQ(t.termination, Termination::kCompleted);
  EXPECT_EQ(t.message, "run.max_time reached");
  EXPECT_NEAR(t.strain, 4.0, 0.01);
  EXPECT_FALSE(t.phi.converged);
}

// Numbers captured from main at commit 605beed (before Simulation was split into
// phases, sampler, checkpoint and diagnostics) for Tiny(), run with
// `dst run` (the same configuration from YAML), read back from /summary in hex:
// the split must not change one bit. A change of physics changes them on
// purpose (bump kPhysicsVersion and capture again).
// The error bars are compared to 1e-12 relative, the values bit for bit: the
// blocking sums are rounded differently by other builds (the sanitizer build's
// optimisation level changed the last bits of rkc's phi error, not its value).
// One summary captured from `dst run`, as hex floats.
struct CapturedSummary {
  double phi, phi_err, eta, eta_err, mu, chi_f, chi_f_force, z, pressure, sigma_xy;
  double strain, transient_strain, max_overlap, dt;
  long steps;
  long samples;
};

void ExpectCapturedSummary(const char* label, const RunSummary& s, const CapturedSummary& want) {
  SCOPED_TRACE(label);
  ASSERT_EQ(s.termination, Termination::kCompleted) << s.message;
  EXPECT_EQ(s.phi.value, want.phi);
  EXPECT_NEAR(s.phi.err, want.phi_err, 1e-12 * want.phi_err);
  EXPECT_EQ(s.eta.value, want.eta);
  EXPECT_NEAR(s.eta.err, want.eta_err, 1e-12 * want.eta_err);
  EXPECT_EQ(s.mu.value, want.mu);
  EXPECT_EQ(s.chi_f.value, want.chi_f);
  EXPECT_EQ(s.chi_f_force.value, want.chi_f_force);
  EXPECT_EQ(s.z.value, want.z);
  EXPECT_EQ(s.pressure.value, want.pressure);
  EXPECT_EQ(s.sigma_xy.value, want.sigma_xy);
  EXPECT_EQ(s.strain, want.strain);
  EXPECT_EQ(s.transient_strain, want.transient_strain);
  EXPECT_EQ(s.max_overlap, want.max_overlap);
  EXPECT_EQ(s.dt, want.dt);
  EXPECT_EQ(s.steps, want.steps);
  EXPECT_EQ(s.samples, want.samples);
}

TEST(Simulation, SummaryEqualsTheOneCapturedBeforeTheSplit) {
  RunConfig c = Tiny();
  ExpectCapturedSummary("euler", RunFresh(c, "captured_euler"),
                        {0x1.47ed3a45621b3p-1, 0x1.0d77ee0909598p-10, 0x1.2f03e3fc1727ep+5, 0x1.0c163d7270e9ep+2,
                         0x1.7709acdf25a1fp-1, 0x1.e84ceeab453aep-1, 0x1.ff71ca98469b6p-1, 0x1.0aff2081deb4bp+1,
                         0x1.08c0857ee7bd5p+0, 0x1.83dc0519b73d5p-1, 0x1.0003350c20f99p+0, 0x1.99af4b2a466c4p-3,
                         0x1.3823a98977600p-7, 0x1.02c8454f28356p-8, 12663, 40});
  c.run.integrator = Integrator::kRkc;
  c.run.rkc_stages = 8;
  ExpectCapturedSummary("rkc", RunFresh(c, "captured_rkc"),
                        {0x1.47ebfa2ee5adbp-1, 0x1.0f73a2d91a2d1p-10, 0x1.2f8745e1a1376p+5, 0x1.0ca6626c25597p+2,
                         0x1.77cd693995ed7p-1, 0x1.e93f5173a02bbp-1, 0x1.ff7a382aff035p-1, 0x1.0a096eb35b1f3p+1,
                         0x1.08a92f41abcfbp+0, 0x1.8484307cf7513p-1, 0x1.0058685db959dp+0, 0x1.9c29c0e701da8p-3,
                         0x1.396eb8ce32f80p-7, 0x1.f6a34f2634357p-4, 408, 40});
}

// Enough disks that the pair list spans many of the force pass's pair blocks and
// the Euler move many disk blocks (dynamics.cpp), and a re-sort (>= kSortDisksFromN):
// Tiny()'s height in a cell 17x wider, for a short run.
RunConfig SeveralBlocks() {
  RunConfig c = Tiny();
  c.system.n = 2048;
  c.system.lx = 12.0 * 2048.0 / 120.0;
  c.run.strain = 0.1;
  c.run.settle_strain = 0.02;
  c.run.settle_time = 20.0;
  c.run.transient = 0.02;
  c.run.sample_every = 0.01;
  return c;
}

// Captured at 5fed925, before the force pass ran over blocks of pairs and the
// Euler move over blocks of disks (from this test, with the kernel as it was): the
// blocks keep every disk's force summed in list order, so not one bit may change.
// One thread: the fused kernel on most steps, the storing one on the sample steps
// (FusedVsStored.SameBitsOverManyBlocksForEveryThreadCount covers two threads).
TEST(Simulation, SummaryOfSeveralBlocksEqualsTheOneCapturedBeforeTheBlocks) {
  RunConfig c = SeveralBlocks();
  const CapturedSummary euler{0x1.73e029d0ed8b9p-1, 0x1.624758345d83ep-11, 0x1.131e71c17f44ap+7, 0x1.a0db784eb1081p-1,
                              0x1.3d19f08d97df7p-1, 0x1.fb41772eeff3fp-1,  0x1.fff790b9c739cp-1, 0x1.4303c0d67d3ap+1,
                              0x1.1c4c0ada4df7fp+2, 0x1.6026f801ea954p+1,  0x1.999b140fd142p-4,  0x1.48b7444448d8ap-6,
                              0x1.e385570967f3fp-6, 0x1.01d0fe53ac964p-8,  1271, 8};
  const CapturedSummary rkc{0x1.73d8493393188p-1, 0x1.5a5304e7856b2p-11, 0x1.13a1d06e24f2cp+7, 0x1.5cd17ae6a772p-1,
                            0x1.3c587011bf7e2p-1, 0x1.fb22cc4bd0f45p-1,  0x1.fff78768b9edcp-1, 0x1.42e0cfa77872bp+1,
                            0x1.1d820487595cdp+2, 0x1.60cf1f454e038p+1,  0x1.9a9fea1d95214p-4, 0x1.688c69a995acfp-6,
                            0x1.e65ac3094aec1p-6, 0x1.f4c30487fa8cap-4,  41, 8};
  ExpectCapturedSummary("euler", RunFresh(c, "blocks_euler"), euler);
  c.run.integrator = Integrator::kRkc;
  c.run.rkc_stages = 8;
  ExpectCapturedSummary("rkc", RunFresh(c, "blocks_rkc"), rkc);
}

TEST(Simulation, BitwiseSameResultForEveryThreadCount) {
  // The pair pass splits across threads without races and the scatter runs in list
  // order, so the thread count cannot change a single bit.
  RunConfig c = Tiny();
  RunOptions o1, o2;
  o1.output_dir = testing::TempDir("threads1");
  o2.output_dir = testing::TempDir("threads2");
  const RunSummary one = RunSimulation(c, testing::TestProvenance("threads"), o1);
  c.run.threads = 2;
  const RunSummary two = RunSimulation(c, testing::TestProvenance("threads"), o2);
  testing::ExpectSameSummary(one, two);
}

// Runs c into o.output_dir and stops it, as SIGINT would, once the shear strain
// passes stop_at (the run keeps its checkpoint); o is left without the stop hooks.
RunSummary RunUntilStrain(const RunConfig& c, const std::string& hash, RunOptions& o, double stop_at) {
  std::atomic<bool> stop{false};
  o.stop_requested = &stop;
  o.progress_interval_seconds = 0.0;
  o.on_progress = [&](const Progress& p) {
    if (p.phase == Phase::kShear && p.strain > stop_at) stop = true;
  };
  const RunSummary s = RunSimulation(c, testing::TestProvenance(hash), o);
  o.stop_requested = nullptr;
  o.on_progress = nullptr;
  return s;
}

// Tiny() with a checkpoint every 0.25 strain: the resume and damaged-checkpoint cases.
RunConfig Checkpointing(RunConfig c = Tiny()) {
  c.run.checkpoint_every = 0.25;
  return c;
}

// A run interrupted once its shear strain passed stop_at, in the folder `name`
// (also its config hash): its checkpoint, and the options that resume it.
struct InterruptedRun {
  std::string hash;
  RunOptions options;
  std::string checkpoint;
  RunSummary Resume(const RunConfig& c) { return RunSimulation(c, testing::TestProvenance(hash), options); }
};
InterruptedRun InterruptAt(const RunConfig& c, const std::string& name, double stop_at) {
  InterruptedRun r;
  r.hash = name;
  r.options.output_dir = testing::TempDir(name);
  r.checkpoint = r.options.output_dir + "/checkpoint.h5";
  const RunSummary s = RunUntilStrain(c, name, r.options, stop_at);
  EXPECT_EQ(s.termination, Termination::kInterrupted) << s.message;
  EXPECT_TRUE(std::filesystem::exists(r.checkpoint));
  return r;
}

TEST(Simulation, ResumedFromCheckpointEqualsStraightRun) {
  const RunConfig c = Checkpointing();
  const RunSummary full = RunFresh(c, "straight");
  ASSERT_EQ(full.termination, Termination::kCompleted);

  // Interrupt twice at different points, then let it finish.
  InterruptedRun broken = InterruptAt(c, "broken", 0.4);
  const RunSummary again = RunUntilStrain(c, broken.hash, broken.options, 0.7);
  ASSERT_EQ(again.termination, Termination::kInterrupted) << again.message;
  ASSERT_TRUE(std::filesystem::exists(broken.checkpoint));
  ASSERT_FALSE(std::filesystem::exists(broken.options.output_dir + "/run.h5"));
  const RunSummary resumed = broken.Resume(c);
  ASSERT_EQ(resumed.termination, Termination::kCompleted);
  testing::ExpectSameSummary(full, resumed);
  EXPECT_FALSE(std::filesystem::exists(broken.checkpoint));
}

// dst show CHECKPOINT.h5: the summary a run would report if it ended at its
// checkpoint. Over a finished run's file it is that run's own summary, bit for bit
// (the same code summarises both); over a checkpoint it averages the series so far.
TEST(Simulation, SummaryIfEndedNowOfAFinishedRunIsItsSummary) {
  const RunConfig c = Checkpointing();
  RunOptions o;
  o.output_dir = testing::TempDir("ended_now_full");
  const RunSummary full = RunSimulation(c, testing::TestProvenance("ended_now_full"), o);
  ASSERT_EQ(full.termination, Termination::kCompleted) << full.message;
  const RunArchive finished = ReadRunArchive(o.output_dir + "/run.h5");
  RunSummary now = SummaryIfEndedNow(finished, c);
  EXPECT_EQ(now.termination, Termination::kInterrupted);
  EXPECT_NE(now.message.find("in progress"), std::string::npos) << now.message;
  now.termination = full.termination;
  testing::ExpectSameSummary(full, now);
}

TEST(Simulation, SummaryIfEndedNowOfACheckpointAveragesItsSeriesSoFar) {
  const RunConfig c = Checkpointing();
  InterruptedRun broken = InterruptAt(c, "ended_now_checkpoint", 0.6);
  const RunArchive checkpoint = ReadRunArchive(broken.checkpoint);
  ASSERT_FALSE(checkpoint.has_summary);
  const RunSummary now = SummaryIfEndedNow(checkpoint, c);
  EXPECT_EQ(now.termination, Termination::kInterrupted);
  EXPECT_NE(now.message.find(fmt::format("shear strain {:.4g} of {:.4g}", checkpoint.counters.strain, c.run.strain)),
            std::string::npos)
      << now.message;
  EXPECT_EQ(now.strain, checkpoint.counters.strain);
  EXPECT_LT(now.strain, c.run.strain);
  EXPECT_EQ(now.cpu_seconds, checkpoint.counters.cpu_seconds);
  // run.transient = 0.2 of TinyPressureRun: phi is the plain mean of the samples from there.
  const Series& se = checkpoint.series;
  const auto first = static_cast<std::size_t>(
      std::lower_bound(se.strain.begin(), se.strain.end(), c.run.transient) - se.strain.begin());
  ASSERT_LT(first + 4, se.size());
  double sum = 0.0;
  for (std::size_t k = first; k < se.size(); ++k) sum += se.values.at("phi")[k];
  EXPECT_EQ(now.samples, static_cast<long>(se.size() - first));
  EXPECT_EQ(now.transient_strain, se.strain[first]);
  EXPECT_NEAR(now.phi.value, sum / static_cast<double>(se.size() - first), 1e-12);
  EXPECT_GT(now.phi.err, 0.0);
}

// rkc keeps no state between steps beyond the run's (positions, walls, springs),
// so a resumed rkc run is bitwise the straight one too, with friction (CLM) on.
TEST(Simulation, RkcResumedFromCheckpointEqualsStraightRun) {
  RunConfig c = Checkpointing();
  c.run.integrator = Integrator::kRkc;
  c.run.rkc_stages = 8;
  c.run.strain = 2.0;
  const RunSummary full = RunFresh(c, "rkc_straight");
  ASSERT_EQ(full.termination, Termination::kCompleted) << full.message;
  EXPECT_NEAR(full.dt, IntegratorTimeStep(c, full.dt / IntegratorTimeStep(c, 1.0)), 1e-15);
  const RunSummary resumed = InterruptAt(c, "rkc_broken", 0.9).Resume(c);
  ASSERT_EQ(resumed.termination, Termination::kCompleted);
  testing::ExpectSameSummary(full, resumed);
  // The same physics as Euler on the same scene, within the noise of 1.8 strain.
  RunConfig e = c;
  e.run.integrator = Integrator::kEuler;
  const RunSummary ref = RunFresh(e, "rkc_vs_euler");
  ASSERT_EQ(ref.termination, Termination::kCompleted);
  EXPECT_NEAR(full.phi.value, ref.phi.value, 0.02);
  EXPECT_NEAR(full.mu.value, ref.mu.value, 0.25 * ref.mu.value);
  // One rkc step spans beta/2 = 17 Euler steps of dt at 8 stages, eps = 2.
  EXPECT_GT(full.dt, 10.0 * ref.dt);
}

TEST(Simulation, CheckpointOfAnOlderBuildResumesWithTheNewObservableUnknown) {
  // A run interrupted under a build that did not sample chi_f_force resumes under
  // this one: the other estimates are as a straight run's, chi_f_force is NaN
  // (its samples before the resume are unknown), and a finished run has it.
  const RunConfig c = Checkpointing();
  const RunSummary full = RunFresh(c, "straight_new_observable");
  ASSERT_EQ(full.termination, Termination::kCompleted);
  EXPECT_GT(full.chi_f_force.value, 0.0);
  EXPECT_LE(full.chi_f_force.value, 1.0);
  EXPECT_GE(full.chi_f_force.value, full.chi_f.value);  // CLM: the strong contacts are the frictional ones

  InterruptedRun broken = InterruptAt(c, "old_checkpoint", 0.5);
  {
    const hid_t file = H5Fopen(broken.checkpoint.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    ASSERT_GE(H5Ldelete(file, "/observables/chi_f_force", H5P_DEFAULT), 0);
    // That build wrote no checksum either (one left in place would now be wrong).
    ASSERT_GE(H5Adelete(file, "content_checksum"), 0);
    H5Fclose(file);
  }
  const RunSummary resumed = broken.Resume(c);
  ASSERT_EQ(resumed.termination, Termination::kCompleted) << resumed.message;
  EXPECT_EQ(resumed.phi.value, full.phi.value);
  EXPECT_EQ(resumed.eta.value, full.eta.value);
  EXPECT_EQ(resumed.chi_f.value, full.chi_f.value);
  EXPECT_TRUE(std::isnan(resumed.chi_f_force.value));
}

// Flips count bytes of path where the first 4 doubles of values are stored
// (small datasets are contiguous and uncompressed): a checkpoint damaged on disk.
void FlipBytesOfDataset(const std::string& path, const std::vector<double>& values, std::size_t count) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  ASSERT_GE(values.size(), 4u);
  const std::string needle(reinterpret_cast<const char*>(values.data()), 4 * sizeof(double));
  const std::size_t at = bytes.find(needle);
  ASSERT_NE(at, std::string::npos) << "dataset bytes not found in " << path;
  ASSERT_LE(at + count, bytes.size());
  for (std::size_t k = 0; k < count; ++k) bytes[at + k] = static_cast<char>(bytes[at + k] ^ 0x5a);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

TEST(Simulation, ACheckpointWithFlippedBytesIsRefusedByItsChecksum) {
  const std::string checkpoint = InterruptAt(Checkpointing(), "flipped_checkpoint", 0.5).checkpoint;
  std::string why;
  ContentChecksum checksum = ContentChecksum::kAbsent;
  ASSERT_TRUE(IsRunFile(checkpoint, &why, &checksum)) << why;
  EXPECT_EQ(checksum, ContentChecksum::kVerified);
  EXPECT_EQ(RunFileCorruption(checkpoint), "");
  const RunArchive saved = ReadRunArchive(checkpoint);
  FlipBytesOfDataset(checkpoint, saved.state.p.x, 64);
  EXPECT_NE(RunFileCorruption(checkpoint).find("corrupt"), std::string::npos);
  EXPECT_FALSE(IsRunFile(checkpoint, &why));
  EXPECT_NE(why.find("corrupt"), std::string::npos) << why;
  EXPECT_NE(why.find("checkpoint.h5"), std::string::npos) << why;
  EXPECT_THROW(ReadRunArchive(checkpoint), std::runtime_error);
  EXPECT_THROW(ReadRunSummary(checkpoint), std::runtime_error);
}

// A corrupt checkpoint is set aside (kept, renamed) and the run restarts from
// scratch: it ends exactly as a straight run, never from the damaged state.
TEST(Simulation, ACorruptCheckpointIsSetAsideAndTheRunRestartsFromScratch) {
  const RunConfig c = Checkpointing();
  const RunSummary full = RunFresh(c, "set_aside_straight");
  ASSERT_EQ(full.termination, Termination::kCompleted);

  InterruptedRun broken = InterruptAt(c, "set_aside_broken", 0.5);
  FlipBytesOfDataset(broken.checkpoint, ReadRunArchive(broken.checkpoint).state.p.x, 64);
  ::testing::internal::CaptureStderr();
  const RunSummary resumed = broken.Resume(c);
  const std::string err = ::testing::internal::GetCapturedStderr();
  ASSERT_EQ(resumed.termination, Termination::kCompleted) << resumed.message;
  testing::ExpectSameSummary(full, resumed);
  EXPECT_NE(err.find("set aside"), std::string::npos) << err;
  EXPECT_NE(err.find("restarts from scratch"), std::string::npos) << err;
  int set_aside = 0;
  for (const auto& entry : std::filesystem::directory_iterator(broken.options.output_dir))
    if (entry.path().filename().string().rfind("checkpoint.h5.corrupt-", 0) == 0) ++set_aside;
  EXPECT_EQ(set_aside, 1);

  // A truncated checkpoint is set aside too.
  InterruptedRun truncated = InterruptAt(c, "set_aside_truncated", 0.5);
  std::filesystem::resize_file(truncated.checkpoint, std::filesystem::file_size(truncated.checkpoint) / 2);
  ::testing::internal::CaptureStderr();
  const RunSummary restarted = truncated.Resume(c);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("set aside"), std::string::npos);
  testing::ExpectSameSummary(full, restarted);
}

// A record that is not a regular file is rejected with its path, without
// blocking (a FIFO) or reading without end (a device).
TEST(Simulation, RunFilesThatAreNotRegularFilesAreRejected) {
  const std::string dir = testing::TempDir("not_regular");
  std::string why;
  std::filesystem::create_directories(dir + "/a_directory.h5");
  EXPECT_FALSE(IsRunFile(dir + "/a_directory.h5", &why));
  EXPECT_NE(why.find("a_directory.h5"), std::string::npos) << why;
  ASSERT_EQ(::mkfifo((dir + "/a_fifo.h5").c_str(), 0600), 0);
  EXPECT_FALSE(IsRunFile(dir + "/a_fifo.h5", &why));
  EXPECT_NE(why.find("not a regular file"), std::string::npos) << why;
  std::filesystem::create_symlink("/dev/zero", dir + "/a_device.h5");
  EXPECT_FALSE(IsRunFile(dir + "/a_device.h5", &why));
  EXPECT_THROW(ReadRunArchive(dir + "/a_device.h5"), std::runtime_error);
}

TEST(Simulation, CheckpointOfAnotherConfigurationIsRefused) {
  const RunConfig c = Tiny();
  InterruptedRun one = InterruptAt(c, "foreign", 0.3);
  EXPECT_THROW(RunSimulation(c, testing::TestProvenance("another configuration"), one.options), std::runtime_error);
  EXPECT_TRUE(std::filesystem::exists(one.checkpoint));  // nothing lost
}

TEST(Simulation, FinishedRunIsNotRecomputed) {
  RunConfig c = Tiny();
  RunOptions o;
  o.output_dir = testing::TempDir("finished");
  const RunSummary a = RunSimulation(c, testing::TestProvenance("fin"), o);
  const auto stamp = std::filesystem::last_write_time(o.output_dir + "/run.h5");
  const RunSummary b = RunSimulation(c, testing::TestProvenance("fin"), o);
  testing::ExpectSameSummary(a, b);
  EXPECT_EQ(stamp, std::filesystem::last_write_time(o.output_dir + "/run.h5"));
}

TEST(Simulation, RunFileIsSelfDescribingH5md) {
  RunConfig c = Tiny();
  c.output.snapshot_every = 0.5;
  RunOptions o;
  o.output_dir = testing::TempDir("h5md");
  const RunSummary s = RunSimulation(c, testing::TestProvenance("h5md"), o);
  const std::string path = o.output_dir + "/run.h5";
  std::string why;
  ASSERT_TRUE(IsRunFile(path, &why)) << why;
  Provenance p;
  const RunSummary back = ReadRunSummary(path, &p);
  EXPECT_EQ(back.eta.value, s.eta.value);
  // The cost is recorded as CPU time too: positive, and read back as written.
  EXPECT_GT(s.cpu_seconds, 0.0);
  EXPECT_EQ(back.cpu_seconds, s.cpu_seconds);
  EXPECT_EQ(back.wall_seconds, s.wall_seconds);
  EXPECT_EQ(p.config_hash, "h5md");
  EXPECT_EQ(p.resolved_yaml, "test: h5md\n");
  EXPECT_EQ(p.seed, c.system.seed);
  EXPECT_FALSE(p.git_describe.empty());
  const RunArchive a = ReadRunArchive(path);
  EXPECT_GE(a.snapshots.size(), 3u);  // strain 0, 0.5 and the final state
  EXPECT_EQ(a.state.n_free, c.system.n);
  EXPECT_GT(a.series.size(), 40u);
  EXPECT_TRUE(a.series.values.count("chi_f"));
}

TEST(Simulation, TruncatedOrForeignFilesAreRejected) {
  const std::string dir = testing::TempDir("foreignfile");
  const std::string junk = dir + "/junk.h5";
  std::ofstream(junk) << "not hdf5";
  std::string why;
  EXPECT_FALSE(IsRunFile(junk, &why));
  EXPECT_NE(why.find("junk.h5"), std::string::npos);
  EXPECT_THROW(ReadRunArchive(junk), std::runtime_error);
  EXPECT_THROW(ReadRunSummary(dir + "/missing.h5"), std::runtime_error);
}

TEST(Simulation, WarmStartFromEarlierRun) {
  RunConfig c = Tiny();
  RunOptions o1;
  o1.output_dir = testing::TempDir("warm1");
  const RunSummary first = RunSimulation(c, testing::TestProvenance("w1"), o1);
  RunConfig next = c;
  next.control.J = 1e-2;
  next.initial.from = o1.output_dir + "/run.h5";
  RunOptions o2;
  o2.output_dir = testing::TempDir("warm2");
  const RunSummary second = RunSimulation(next, testing::TestProvenance("w2"), o2);
  EXPECT_EQ(second.termination, Termination::kCompleted);
  EXPECT_GT(second.phi.value, 0.5);
  RunConfig wrong = next;
  wrong.system.n = 100;
  RunOptions o3;
  o3.output_dir = testing::TempDir("warm3");
  try {
    RunSimulation(wrong, testing::TestProvenance("w3"), o3);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("system.n"), std::string::npos) << e.what();
  }
  (void)first;
}

TEST(Simulation, VolumeControlHoldsTheGap) {
  RunConfig c = Tiny();
  c.control.mode = ControlMode::kVolume;
  c.control.phi = 0.7;
  c.control.rate = 1e-2;
  c.contact.kn = 2e4;
  RunOptions o;
  o.output_dir = testing::TempDir("volume");
  const RunSummary s = RunSimulation(c, testing::TestProvenance("vol"), o);
  ASSERT_EQ(s.termination, Termination::kCompleted) << s.message;
  const RunArchive a = ReadRunArchive(o.output_dir + "/run.h5");
  EXPECT_NEAR(a.state.global_phi(), 0.7, 1e-9);
  EXPECT_GT(s.pressure.value, 0.0);
  EXPECT_NEAR(s.J, s.gammadot / s.pressure.value, 1e-12);
}

// Each method pushed past its limit stops with a message that names the cause.
// The measured shear is the paper's model: under pressure control the wall moves,
// and the fluid does not follow it in y (physics version 4). With no contact force
// every free disk then moves with the affine flow gammadot (y - y_mid) x exactly.
TEST(MeasuredShear, FluidHasNoYVelocityUnderPressureControl) {
  RunConfig c = testing::SmallPressureRun(1e-2, 120, 12.0);
  SystemState s = CreateRandomPacking(c);
  const MotionParams measured = MeasuredShearMotion(c, s);
  EXPECT_FALSE(measured.drained);
  EXPECT_EQ(measured.wall, WallMotion::kPressureLoad);
  std::fill(s.p.fx.begin(), s.p.fx.end(), 0.0);
  std::fill(s.p.fy.begin(), s.p.fy.end(), 0.0);
  std::fill(s.p.torque.begin(), s.p.torque.end(), 0.0);
  ComputeVelocities(s, measured);
  ASSERT_LT(s.v_top, 0.0);  // unbalanced load: the wall moves, the fluid must not
  for (int k = 0; k < s.n_free; ++k) {
    ASSERT_EQ(s.p.vy[k], 0.0) << "disk " << k;
    ASSERT_DOUBLE_EQ(s.p.vx[k], c.control.J * (s.p.y[k] - s.y_mid())) << "disk " << k;
  }
  // The drained settle (a preparation device) is what this excludes.
  MotionParams drained = measured;
  drained.drained = true;
  ComputeVelocities(s, drained);
  double largest_vy = 0.0;
  for (int k = 0; k < s.n_free; ++k) largest_vy = std::max(largest_vy, std::abs(s.p.vy[k]));
  EXPECT_GT(largest_vy, 0.0);
  // Volume control: the walls stay put.
  c.control.mode = ControlMode::kVolume;
  EXPECT_EQ(MeasuredShearMotion(c, s).wall, WallMotion::kFixedGap);
}

TEST(Stability, TooLargeTimeStepStopsWithClearMessage) {
  RunConfig c = Tiny();
  c.run.dt_factor = 1.0;
  c.run.max_overlap = 0.02;
  c.control.J = 0.05;
  RunOptions o;
  o.output_dir = testing::TempDir("dt");
  const RunSummary s = RunSimulation(c, testing::TestProvenance("dt"), o);
  // dt_factor = 1 sits on the single-contact bound; many-contact disks exceed it.
  ASSERT_EQ(s.termination, Termination::kBlowUp);
  EXPECT_NE(s.message.find("run.dt_factor"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("step"), std::string::npos) << s.message;
  EXPECT_EQ(s.message.find("rose smoothly"), std::string::npos) << s.message;
  EXPECT_FALSE(std::filesystem::exists(o.output_dir + "/run.h5"));
}

// Compaction (its first stage under 10 P) and settling squeeze Tiny()'s pairs to 0.0195 of their
// diameter, the (undrained) measured shear to 0.0095 (physics version 4). The states
// before shearing are discarded, so there a run stops only beyond
// TransientOverlapBound; the shear phase keeps run.max_overlap.
TEST(Stability, ASqueezeBeforeShearingStopsTheRunOnlyBeyondTheTransientBound) {
  EXPECT_DOUBLE_EQ(TransientOverlapBound(RunSettings{}), 0.3);
  RunSettings loose;
  loose.max_overlap = 0.2;
  EXPECT_DOUBLE_EQ(TransientOverlapBound(loose), 0.5);
  loose.max_overlap = 0.6;
  EXPECT_DOUBLE_EQ(TransientOverlapBound(loose), 0.6);

  RunConfig c = Tiny();
  c.run.max_overlap = 0.017;  // below the transient peak, above the sheared one
  const RunSummary s = RunFresh(c, "transient_squeeze");
  ASSERT_EQ(s.termination, Termination::kCompleted) << s.message;
  EXPECT_LT(s.max_overlap, c.run.max_overlap);

  c.run.max_overlap = 0.005;  // 3 x 0.005 is below the transient peak too
  const RunSummary t = RunFresh(c, "transient_squeeze_beyond");
  ASSERT_EQ(t.termination, Termination::kBlowUp);
  EXPECT_NE(t.message.find("the bound before shearing"), std::string::npos) << t.message;
}

TEST(Stability, TheShearPhaseKeepsRunMaxOverlap) {
  RunConfig c = Tiny();
  // Below the sheared peak; the bound before shearing, 0.024, is above the peak there.
  c.run.max_overlap = 0.008;
  const RunSummary s = RunFresh(c, "shear_overlap");
  ASSERT_EQ(s.termination, Termination::kBlowUp) << "sheared peak " << s.max_overlap;
  EXPECT_NE(s.message.find("exceeds run.max_overlap = 0.008 at step"), std::string::npos) << s.message;
  // A load the springs cannot carry, not an unstable step: the message says so.
  EXPECT_NE(s.message.find("rose smoothly"), std::string::npos) << s.message;
}

// Too many rkc stages for the state: at J = 0.1 a 64-stage step shears ~0.3 strain
// and moves disks by diameters; the displacement guard (a quarter of the list's
// skin) stops the run and names the keys, instead of missing contacts silently.
TEST(Stability, RkcStepTooLargeForTheStateIsNamed) {
  RunConfig c = testing::SmallPressureRun(0.1, 120, 12.0);
  c.system.seed = 3;
  c.friction.fcl = 1.0;
  c.run.settle_strain = 0.2;
  c.run.settle_time = 100.0;
  c.run.undrained_settle_time = 100.0;
  c.run.integrator = Integrator::kRkc;
  c.run.rkc_stages = 64;
  c.run.rkc_damping = 0.0;
  c.run.dt_factor = 0.45;
  const RunSummary s = RunFresh(c, "rkc_too_large");
  ASSERT_EQ(s.termination, Termination::kBlowUp) << s.message;
  EXPECT_NE(s.message.find("in one rkc step"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("run.rkc_stages"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("run.dt_factor"), std::string::npos) << s.message;
}

TEST(Stability, ShearRateTooHighForStiffnessIsNamed) {
  RunConfig c = Tiny();
  c.control.J = 5.0;  // k_n/(zeta gammadot d) = 2000/(39 * 5) ~ 10
  const RunSummary s = RunFresh(c, "fastshear");
  ASSERT_EQ(s.termination, Termination::kBlowUp);
  EXPECT_NE(s.message.find("shear rate is too high"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("control.J"), std::string::npos) << s.message;
}

TEST(Stability, TooSoftDisksStopWithClearMessage) {
  RunConfig c = Tiny();
  c.contact.kn = 5.0;  // k_n/P = 5: overlaps of order P d / k_n = 0.2 d
  const RunSummary s = RunFresh(c, "soft");
  ASSERT_EQ(s.termination, Termination::kBlowUp);
  EXPECT_NE(s.message.find("contact.kn"), std::string::npos) << s.message;
}

TEST(Config, IsValidNamesKeyValueAndConstraint) {
  RunConfig c;
  std::string why;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.control.J = -1;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_EQ(why, "control.J: -1: must be > 0");
  c = RunConfig{};
  c.run.dt_factor = 1.5;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("run.dt_factor"), std::string::npos);
  c = RunConfig{};
  c.friction.fcl = std::nan("");
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_EQ(why, "friction.fcl: nan: must be finite");
  // The first and the last real-valued key of IsValid's list.
  c = RunConfig{};
  c.system.lx = std::nan("");
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_EQ(why, "system.lx: nan: must be finite");
  c = RunConfig{};
  c.output.snapshot_every = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_EQ(why, "output.snapshot_every: inf: must be finite");
}

// Under volume control f_cl is the force unit (DeriveUnits sets it to 1), so
// friction.fcl is never read: a value other than the default is refused, naming
// the key, instead of being silently ignored. Pressure control reads it.
TEST(Config, FclUnderVolumeControlIsRefusedNotIgnored) {
  RunConfig c;
  c.control.mode = ControlMode::kVolume;
  std::string why;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  const double default_fcl = c.friction.fcl;
  c.friction.fcl = 0.5;
  EXPECT_EQ(DeriveUnits(c).critical_load, 1.0);  // what the engine would have used
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_EQ(why.rfind("friction.fcl: 0.5: is not read under control.mode volume", 0), 0u) << why;
  c.friction.fcl = default_fcl;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.control.mode = ControlMode::kPressure;
  c.friction.fcl = 0.5;
  EXPECT_TRUE(c.IsValid(&why)) << why;
  EXPECT_EQ(DeriveUnits(c).critical_load, 0.5);
}

// A configuration that could only measure nothing is refused before the run,
// naming the key: a band of excluded layers wider than any gap the disks can fill,
// and a run.max_time that ends the run before run.transient.
TEST(Config, RunsThatCannotMeasureAreRefusedBeforeTheyStart) {
  RunConfig c = Tiny();
  std::string why;
  ASSERT_TRUE(c.IsValid(&why)) << why;
  c.system.excluded_layers = 1000.0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_EQ(why.rfind("system.excluded_layers: 1000: leaves no band", 0), 0u) << why;
  c.control.mode = ControlMode::kVolume;
  c.control.phi = 0.8;
  c.control.rate = 0.1;
  c.system.excluded_layers = 12.0;  // the gap at phi 0.8 is ~11 d, at most 22 d
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("control.phi"), std::string::npos) << why;
  c.system.excluded_layers = 2.0;
  EXPECT_TRUE(c.IsValid(&why)) << why;

  c = Tiny();  // J = 0.02, run.transient = 0.2
  c.run.max_time = 5.0;  // 0.1 strain
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_EQ(why.rfind("run.max_time: 5: ends the run at strain 0.1", 0), 0u) << why;
  EXPECT_NE(why.find("raise run.max_time above 10"), std::string::npos) << why;
  c.run.max_time = 20.0;  // 0.4 strain: past the transient
  EXPECT_TRUE(c.IsValid(&why)) << why;
}

// A run that reached its end without measuring is not complete: it ends in
// no_measurement, names the limit and the key, reports NaN, writes no run.h5.
TEST(Simulation, TooFewSamplesAfterTheTransientIsNoMeasurement) {
  RunConfig c = Tiny();
  c.run.transient = 0.95;  // samples every 0.02 to strain 1: two after the transient
  const std::string dir = testing::TempDir("few_samples");
  RunOptions o;
  o.output_dir = dir;
  const RunSummary s = RunSimulation(c, testing::TestProvenance("few_samples"), o);
  ASSERT_EQ(s.termination, Termination::kNoMeasurement) << s.message;
  EXPECT_STREQ(ToString(s.termination), "no_measurement");
  EXPECT_NE(s.message.find("run.strain = 1"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("run.transient = 0.95"), std::string::npos) << s.message;
  EXPECT_TRUE(std::isnan(s.phi.value));
  EXPECT_TRUE(std::isnan(s.eta.value));
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(dir) / "run.h5"));
}

TEST(Simulation, AnEmptyCentralBandIsNoMeasurement) {
  RunConfig c = Tiny();
  // The gap under P is ~11 d: 2 x 8 excluded layers leave no band, which the
  // configuration alone cannot tell (the bound before the run is the lift-off gap).
  c.system.excluded_layers = 8.0;
  std::string why;
  ASSERT_TRUE(c.IsValid(&why)) << why;
  const RunSummary s = RunFresh(c, "empty_band");
  ASSERT_EQ(s.termination, Termination::kNoMeasurement) << s.message;
  EXPECT_NE(s.message.find("central band was empty"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("lower system.excluded_layers below"), std::string::npos) << s.message;
  EXPECT_TRUE(std::isnan(s.phi.value));
  EXPECT_TRUE(std::isnan(s.z.value));
  // The measurement itself is untouched by the check: a run with a band still measures.
  c.system.excluded_layers = 2.0;
  EXPECT_EQ(RunFresh(c, "band").termination, Termination::kCompleted);
}

}  // namespace
}  // namespace dst

namespace dst {
namespace {

// The x-tiled benchmark scene (large N without compacting a tall cell) is the
// same physics: every copy of a disk feels the force of the original, springs
// across the seam included.
TEST(StepBenchmark, TiledSceneGivesEachCopyTheOriginalForces) {
  RunConfig c = ReferenceScene(128);
  const RunArchive scene = PrepareScene(c, testing::TempDir("tile"), 0.05);
  RunConfig tiled_config = c;
  const RunArchive tiled = TileSceneInX(scene, 3, &tiled_config);
  EXPECT_EQ(tiled_config.system.n, 3 * c.system.n);
  EXPECT_DOUBLE_EQ(tiled_config.system.lx, 3 * scene.state.lx);
  EXPECT_EQ(tiled.history.i.size(), 3 * scene.history.i.size());

  ForceParams fp;
  fp.kn = 2000.0;
  fp.kt = 1000.0;
  fp.model = FrictionModel::kConstant;  // friction everywhere: the springs matter
  fp.mu = 1.0;
  fp.dt = 1e-4;
  const auto forces = [&](const RunArchive& a) {
    SystemState s = a.state;
    NeighborList list(0.3);
    list.Build(s);
    list.SetHistory(a.history.i, a.history.j, a.history.xi_x, a.history.xi_y);
    ComputeContactForces(s, list, fp);
    return s;
  };
  const SystemState one = forces(scene), three = forces(tiled);
  const auto copy_index = [&](int k, int copy) {
    const SystemState& o = scene.state;
    if (k < o.n_free) return copy * o.n_free + k;
    if (k < o.first_top()) return three.first_bottom() + copy * o.n_bottom + (k - o.n_free);
    return three.first_top() + copy * o.n_top + (k - o.first_top());
  };
  double largest = 0.0;
  for (int copy = 0; copy < 3; ++copy)
    for (int k = 0; k < one.total(); ++k) {
      const auto a = static_cast<std::size_t>(k), b = static_cast<std::size_t>(copy_index(k, copy));
      ASSERT_NEAR(three.p.fx[b], one.p.fx[a], 1e-9) << "copy " << copy << " disk " << k;
      ASSERT_NEAR(three.p.fy[b], one.p.fy[a], 1e-9) << "copy " << copy << " disk " << k;
      ASSERT_NEAR(three.p.torque[b], one.p.torque[a], 1e-9) << "copy " << copy << " disk " << k;
      largest = std::max(largest, std::abs(one.p.torque[a]));
    }
  EXPECT_GT(largest, 1e-3);  // tangential springs were carried, not zero
}

}  // namespace
}  // namespace dst
