#include "dst/fitter/hash.hpp"

#include <fmt/format.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace dst::fitter {

std::uint64_t Fnv1a64(std::string_view bytes) {
  // Offset basis and prime from the FNV specification (Fowler, Noll, Vo).
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (unsigned char byte : bytes) {
    hash ^= byte;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

std::string Fnv1a64Hex(std::string_view bytes) { return fmt::format("{:016x}", Fnv1a64(bytes)); }

std::string FileFnv1a64Hex(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}:1:1: file: cannot open for hashing", path));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return Fnv1a64Hex(buffer.str());
}

}  // namespace dst::fitter
