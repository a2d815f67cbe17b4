// Checkpoint I/O of a run: the session clock that a checkpoint banks, writing
// the checkpoint, and reading one back to resume. The file layout itself (and its
// field list) is run_file.cpp's.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include "dst/engine/neighbor_list.hpp"
#include "dst/engine/run_file.hpp"

namespace dst {

// CPU time of this process (user + system, every thread): the cost of a run on
// a shared machine, where wall time also counts the other processes.
double ProcessCpuSeconds();

// Wall and CPU time of this session; a run's totals are the counters' (banked by
// every checkpoint, restored by a resume) plus this session's.
class SessionClock {
 public:
  double WallSeconds(const LoopCounters& banked) const;
  double CpuSeconds(const LoopCounters& banked) const;
  // Moves this session's time into the counters and restarts the session.
  void Bank(LoopCounters* counters);

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point wall_start_ = Clock::now();
  double cpu_start_ = ProcessCpuSeconds();
};

// The contact history beside the list, as the archive stores it.
void CopyContactHistory(const NeighborList& list, ContactHistory* history);

// Writes a (with the list's contact history) to path, checkpoint included.
void WriteCheckpointFile(const std::string& path, RunArchive* a, const NeighborList& list);

// The checkpoint at path to resume from, or none when there is no file. A
// checkpoint that cannot be read (a wrong checksum, truncated, not a dst run
// file, not a regular file) is renamed path.corrupt-<UTC time>, kept, and the
// answer is none: the run restarts from scratch (stderr says so). One without a
// checksum (an older build) is resumed with a warning. Throws when it belongs to
// another configuration (the file is left alone). The
// returned archive keeps current's command line and git describe, has no
// summary, and holds every kObservables series (NaN where an older build did
// not sample it).
std::optional<RunArchive> ReadCheckpointToResume(const std::string& path, const Provenance& current);

}  // namespace dst
