#include "checkpoint.hpp"

#include <filesystem>
#include <limits>
#include <stdexcept>

#include <sys/resource.h>

#include <fmt/format.h>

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

std::optional<RunArchive> ReadCheckpointToResume(const std::string& path, const Provenance& current) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  RunArchive saved = ReadRunArchive(path);
  if (saved.provenance.config_hash != current.config_hash)
    throw std::runtime_error(fmt::format(
        "{} belongs to another configuration (hash {} vs {}): remove it or choose another output folder",
        path, saved.provenance.config_hash, current.config_hash));
  saved.provenance.command_line = current.command_line;
  saved.provenance.git_describe = current.git_describe;
  saved.has_summary = false;
  // A checkpoint written by a build that sampled fewer observables: the missing
  // ones are unknown (NaN) before the resume, so their averages are NaN too.
  for (const char* name : kObservables)
    if (!saved.series.values.count(name))
      saved.series.values[name].assign(saved.series.size(), std::numeric_limits<double>::quiet_NaN());
  return saved;
}

}  // namespace dst
