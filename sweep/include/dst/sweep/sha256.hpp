// SHA-256 (FIPS 180-4), written here so run identity needs no crypto library.
#pragma once

#include <string>

namespace dst::sweep {

// Lower-case hex digest (64 characters) of the bytes.
std::string Sha256Hex(const std::string& bytes);

}  // namespace dst::sweep
