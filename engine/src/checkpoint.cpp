#include "checkpoint.hpp"

#include <ctime>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include <sys/resource.h>

#include <fmt/format.h>
#include <cstdio>

#include "sampler.hpp"

namespace dst {

double ProcessCpuSeconds() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return std::numeric_limits<double>::quiet_NaN();
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

double SessionClock::WallSeconds(const LoopCounters& banked) const {
  return banked.wall_seconds + std::chrono::duration<double>(Clock::now() - wall_start_).count();
}

double SessionClock::CpuSeconds(const LoopCounters& banked) const {
  return banked.cpu_seconds + (ProcessCpuSeconds() - cpu_start_);
}

void SessionClock::Bank(LoopCounters* c) {
  c->wall_seconds += std::chrono::duration<double>(Clock::now() - wall_start_).count();
  wall_start_ = Clock::now();
  const double cpu_now = ProcessCpuSeconds();
  c->cpu_seconds += cpu_now - cpu_start_;
  cpu_start_ = cpu_now;
}

void CopyContactHistory(const NeighborList& list, ContactHistory* h) {
  h->i = list.pi;
  h->j = list.pj;
  h->xi_x = list.xi_x;
  h->xi_y = list.xi_y;
}

void WriteCheckpointFile(const std::string& path, RunArchive* a, const NeighborList& list) {
  CopyContactHistory(list, &a->history);
  WriteRunArchive(path, *a, /*with_checkpoint=*/true);
}

namespace {

// Renames a checkpoint that cannot be read to path.corrupt-<UTC time>, kept for
// inspection, and says so on stderr: the run then starts from scratch.
void SetAsideCorruptCheckpoint(const std::string& path, const std::string& why) {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &utc);
  std::string aside = path + ".corrupt-" + stamp;
  for (int k = 1; std::filesystem::exists(aside); ++k) aside = fmt::format("{}.corrupt-{}-{}", path, stamp, k);
  std::error_code ec;
  std::filesystem::rename(path, aside, ec);
  if (ec)
    throw std::runtime_error(fmt::format("{} is unreadable ({}) and cannot be set aside: {}", path, why, ec.message()));
  fmt::print(stderr, "warning: {}\nwarning: the checkpoint is set aside as {}; the run restarts from scratch\n",
             why, aside);
}

}  // namespace

std::optional<RunArchive> ReadCheckpointToResume(const std::string& path, const Provenance& current) {
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) return std::nullopt;
  RunArchive saved;
  ContentChecksum checksum = ContentChecksum::kAbsent;
  try {
    std::string why;
    if (!IsRunFile(path, &why, &checksum)) throw std::runtime_error(why);
    saved = ReadRunArchive(path);
  } catch (const std::exception& e) {
    // Checkpoints are written atomically, so one that cannot be read (a wrong
    // checksum, truncated, not HDF5) was damaged afterwards: never resume from it.
    SetAsideCorruptCheckpoint(path, e.what());
    return std::nullopt;
  }
  if (checksum == ContentChecksum::kAbsent)
    fmt::print(stderr, "warning: {} has no checksum (written by an older dst): resuming from it unverified\n",
               path);
  if (saved.provenance.config_hash != current.config_hash)
    throw std::runtime_error(fmt::format(
        "{} belongs to another configuration (hash {} vs {}): remove it or choose another output folder",
        path, saved.provenance.config_hash, current.config_hash));
  saved.provenance.command_line = current.command_line;
  saved.provenance.git_describe = current.git_describe;
  saved.provenance.author = current.author;  // who continues the run answers for the file
  saved.has_summary = false;
  // A checkpoint written by a build that sampled fewer observables: the missing
  // ones are unknown (NaN) before the resume, so their averages are NaN too.
  for (const char* name : kObservables)
    if (!saved.series.values.count(name))
      saved.series.values[name].assign(saved.series.size(), std::numeric_limits<double>::quiet_NaN());
  return saved;
}

}  // namespace dst
