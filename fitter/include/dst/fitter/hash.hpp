// FNV-1a 64-bit hash of a file's bytes, recorded in FIT.json so a fit can be
// tied to the exact table it came from. Not cryptographic: it detects changed
// inputs, it does not defend against forged ones.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace dst::fitter {

std::uint64_t Fnv1a64(std::string_view bytes);
// 16 lowercase hex digits.
std::string Fnv1a64Hex(std::string_view bytes);
// Hash of a file's bytes; throws std::runtime_error if it cannot be read.
std::string FileFnv1a64Hex(const std::string& path);

}  // namespace dst::fitter
