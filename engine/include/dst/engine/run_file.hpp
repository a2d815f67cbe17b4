// The run file (H5MD 1.1 layout, schema "dst.run") and the checkpoint, which is the
// same file plus a /checkpoint group holding everything needed to continue exactly.
//   /h5md                      version [1,1], author, creator (dst + git describe)
//   /particles/all             box (edges {step,time,value}), diameter,
//                              position/angle/frictional_contacts {step,time,value}
//   /particles/walls           the same for the wall disks
//   /observables/<name>        {step,time,value} for every sampled quantity, plus strain
//   /observables/velocity_profile  time-independent: v_x per relative height bin,
//                              averaged over every sample
// Every numeric dataset carries an H5MD `unit` attribute (docs/run-file.md).
//   /parameters                resolved YAML, its hash, seed, git describe, command line
//   /summary                   steady-state means and errors (attributes), termination
//   /checkpoint                (checkpoint and final state) positions, velocities,
//                              walls, contact history, counters
// A run's end state (end_state.hpp) is the file's /checkpoint and /parameters alone.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "dst/engine/config.hpp"
#include "dst/engine/state.hpp"
#include "dst/engine/summary.hpp"

namespace dst {

inline constexpr const char* kRunSchemaName = "dst.run";
inline constexpr int kRunSchemaVersion = 1;

struct Provenance {
  std::string resolved_yaml;  // verbatim resolved configuration
  std::string config_hash;    // hash of resolved_yaml
  std::string command_line;
  std::string git_describe;   // filled by the engine if empty
  // The person responsible for the run (/h5md/author): resolved by the caller (the
  // engine reads no environment); empty is written as "unknown".
  std::string author;
  std::uint64_t seed = 0;
};

struct Snapshot {
  long step = 0;
  double time = 0.0, strain = 0.0;
  double gap = 0.0;                    // y_top - y_bottom then (the box moves under pressure control)
  std::vector<double> x, y, theta;     // all particles (free then walls)
  std::vector<int> frictional_contacts;
};

// Sampled observables against strain (one entry per sample).
struct Series {
  std::vector<long long> step;
  std::vector<double> time, strain;
  std::map<std::string, std::vector<double>> values;
  std::size_t size() const { return step.size(); }
};

// Counters of the stepping loop that a restart must restore.
struct LoopCounters {
  long step = 0;          // steps of the shear phase
  long compaction_steps = 0;
  double time = 0.0;      // time of the shear phase
  double strain = 0.0;
  double next_sample = 0.0;
  double next_snapshot = 0.0;
  double next_checkpoint = 0.0;
  double next_target_check = -1.0;  // strain of the next target_rel_error test (< 0: unset)
  double next_disk_sort = -1.0;     // strain of the next re-sort of the disks (< 0: unset; disk_order.hpp)
  double dt = 0.0;
  double wall_seconds = 0.0;  // accumulated over all sessions of the run
  double cpu_seconds = 0.0;   // process CPU time, accumulated likewise
  long list_builds = 0;
};

struct ContactHistory {
  std::vector<int> i, j;
  std::vector<double> xi_x, xi_y;
};

// The velocity profile's sums over consecutive blocks of samples. The transient is
// detected only when the run ends, so the profile of the measured window (the
// samples after it) is formed then, from the blocks that start inside the window.
inline constexpr std::size_t kSamplesPerProfileBlock = 10;
struct VelocityProfileBlocks {
  std::vector<long long> first_sample;  // series index of each block's first sample
  std::vector<double> sum, count;       // block-major: bins values per block
};

struct RunArchive {
  // Which internal units the numbers are in (P = 1 or f_cl = 1): only the `unit`
  // attributes of the file depend on it. Not read back from a file: the run sets it.
  ControlMode control_mode = ControlMode::kPressure;
  Provenance provenance;
  SystemState state;
  ContactHistory history;
  LoopCounters counters;
  Series series;
  std::vector<Snapshot> snapshots;
  std::vector<double> velocity_profile_sum, velocity_profile_count;  // over every sample
  VelocityProfileBlocks velocity_profile_blocks;
  RunSummary summary;
  bool has_summary = false;
};

// Writes atomically: to path + ".part", then rename. Throws on any I/O failure
// (the .part file is removed; an existing file at path is left untouched).
void WriteRunArchive(const std::string& path, const RunArchive& archive, bool with_checkpoint);

// Reads everything (throws with a clear message on a missing, truncated or
// foreign file). The /checkpoint group is required.
RunArchive ReadRunArchive(const std::string& path);

// Reads /summary and /parameters only; also used by `dst show` and the sweep.
RunSummary ReadRunSummary(const std::string& path, Provenance* provenance = nullptr);

// Whether the intact run file at path holds a /summary (a finished run.h5) or not
// (a checkpoint of a run in progress). Throws as ReadRunSummary on a bad file.
bool RunFileHasSummary(const std::string& path);

// Whether a run file's content checksum was checked: files written before the
// checksum existed have none.
enum class ContentChecksum { kVerified, kAbsent };

// Checks that path is a regular file, the root schema attributes, and the
// checksum of every group, dataset and attribute (the "content_checksum" root
// attribute, written last); returns false with *why set otherwise (a wrong
// checksum says "corrupt"; an end state says that it is one and that the full
// run.h5 is needed). *checksum, when given, says whether there was one.
bool IsRunFile(const std::string& path, std::string* why, ContentChecksum* checksum = nullptr);

// Why the file at path is damaged (not a regular file, not readable HDF5, a
// checksum that does not match), or "" when it is intact or, written by an older
// build, has no checksum. Its schema is not judged: an older run file is not corrupt.
std::string RunFileCorruption(const std::string& path);

}  // namespace dst
