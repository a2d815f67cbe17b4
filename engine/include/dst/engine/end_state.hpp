// The end state of a finished run: what a warm start from it reads, in a file
// small enough to commit (end_state.h5, schema "dst.end_state", docs/run-file.md).
//   /                 schema, schema_version, content_checksum
//   /h5md             version [1,1], author, creator (dst + git describe)
//   /parameters       resolved YAML, its hash, seed, git describe, command line
//   /checkpoint       the final state as run.h5's /checkpoint holds it (positions,
//                     velocities, radii, friction coefficients, kinds, walls, box,
//                     tangential-spring history, counters), byte-shuffled and deflated
// A 948-disk state is ~70 KB against the 2-7 MB of its run.h5, whose trajectory
// and observables a warm start never reads. Results folders commit it (run.h5 is
// git-ignored), so a fresh clone can extend a warm-start chain without running the
// chain again. A continuation (--continue-from) needs the full run.h5.
#pragma once

#include <string>

#include "dst/engine/config.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/engine/state.hpp"

namespace dst {

inline constexpr const char* kEndStateSchemaName = "dst.end_state";
inline constexpr int kEndStateSchemaVersion = 1;
// Beside run.h5 in a run's output folder.
inline constexpr const char* kEndStateFileName = "end_state.h5";

struct EndState {
  // As RunArchive::control_mode: only the `unit` attributes depend on it, and it
  // is not read back from a file (the writer sets it).
  ControlMode control_mode = ControlMode::kPressure;
  Provenance provenance;
  SystemState state;
  ContactHistory history;
  LoopCounters counters;
};

// The end state of a finished run held in memory (its /checkpoint fields).
EndState EndStateOf(const RunArchive& archive);

// Writes atomically: to path + ".part", then rename. Throws on any I/O failure
// (the .part file is removed; an existing file at path is left untouched).
void WriteEndState(const std::string& path, const EndState& end);

// Whether ReadEndState can read path: a run file (dst.run, with its /checkpoint
// group) or an end state (dst.end_state), a regular file whose checksum holds
// (an end state must have one; a run file of an older build may lack it). false
// with *why naming the file and the cause otherwise.
bool HoldsEndState(const std::string& path, std::string* why);

// The end state held by a run.h5 (its /checkpoint and /parameters) or an
// end_state.h5: the two read to the same bits. Throws with the file's name on a
// missing, truncated, corrupt or foreign file.
EndState ReadEndState(const std::string& path);

}  // namespace dst
