// Claim files: a run is executed only by the process that created its
// claim.lock with O_CREAT|O_EXCL, so two `dst make` on one results folder never
// run the same run twice. A claim whose pid is dead on this host is stale and
// taken over.
#pragma once

#include <string>

namespace dst::sweep {

// True if this process now holds the claim (the file holds "pid host").
bool TryClaim(const std::string& claim_path);
// Adds the engine's pid ("worker PID") to a claim we hold: a dst make killed
// with -9 leaves its engine running, and the claim must hold while it does.
void RecordClaimWorker(const std::string& claim_path, long worker_pid);
void ReleaseClaim(const std::string& claim_path);

// True if a claim exists and its holder is alive (or on another host, where we
// cannot tell and must assume it is).
bool ClaimHolderAlive(const std::string& claim_path);
std::string ReadClaimHolder(const std::string& claim_path);

std::string HostName();

}  // namespace dst::sweep
