// Claim files: a run is executed only by the process that created its
// claim.lock with O_CREAT|O_EXCL, so two `dst make` on one results folder never
// run the same run twice. A claim records the pid, host, boot id and process
// start time of its holder, so liveness is exact on this host: a dead pid, a pid
// reused by another process (a container restart) and a reboot all make it stale.
// An empty or unparseable claim older than a few seconds (a failed write, a crash
// between open and write) is stale too. Stale claims are taken over with a warning.
#pragma once

#include <string>

namespace dst::sweep {

// True if this process now holds the claim. Throws std::runtime_error (naming the
// path and the cause) when the claim cannot be written; the file is then removed.
bool TryClaim(const std::string& claim_path);
// Adds the engine's pid and start time ("worker PID START") to a claim we hold: a
// dst make killed with -9 leaves its engine running, and the claim must hold while it does.
void RecordClaimWorker(const std::string& claim_path, long worker_pid);
void ReleaseClaim(const std::string& claim_path);

struct ClaimLiveness {
  bool alive = false;
  std::string why;  // e.g. "dst make pid 12 runs, started at tick 3456 as the claim records"
};
// Whether a claim exists and its holder is alive (or on another host, where we
// cannot tell and must assume it is), and why it is believed so.
ClaimLiveness InspectClaim(const std::string& claim_path);
bool ClaimHolderAlive(const std::string& claim_path);
// "pid 12 on node (believed alive: ...)", "nobody" when there is no claim.
std::string ReadClaimHolder(const std::string& claim_path);

std::string HostName();
// /proc/sys/kernel/random/boot_id (empty when unreadable): changes at every boot.
std::string BootId();
// Field 22 of /proc/PID/stat (clock ticks after boot), kUnknownStart when unreadable.
inline constexpr long long kUnknownStart = -1;
long long ProcessStartTicks(long pid);

}  // namespace dst::sweep
