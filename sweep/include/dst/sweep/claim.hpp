// Claim files: a run is executed only by the process that created its
// claim.lock with O_CREAT|O_EXCL, so two `dst make` on one results folder never
// run the same run twice. A claim whose pid is dead on this host is stale and
// taken over.
#pragma once

#include <string>

namespace dst::sweep {

// True if this process now holds the claim. owner_tag names the claimant
// ("pid host" is always written first).
bool TryClaim(const std::string& claim_path);
void ReleaseClaim(const std::string& claim_path);

// True if a claim exists and its holder is alive (or on another host, where we
// cannot tell and must assume it is).
bool ClaimHolderAlive(const std::string& claim_path);
std::string ReadClaimHolder(const std::string& claim_path);

std::string HostName();

}  // namespace dst::sweep
