// Small file helpers: atomic writes (write a temporary beside, then rename, so a
// reader never sees half a file) and whole-file reads.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace dst::sweep {

// Writes text to path via path.tmp.<pid> + rename; creates missing parent folders.
void WriteFileAtomically(const std::string& path, const std::string& text);

// Writes only when the content differs, so unchanged outputs keep their mtime.
// Returns true if the file was (re)written.
bool UpdateFileAtomically(const std::string& path, const std::string& text);

// The whole file, or none when nothing is at path. Throws, naming path, when it
// is not a regular file (a directory, a FIFO, a device, also through a link, or
// a dangling link): such a file is never opened, so nothing blocks or reads
// without end.
std::optional<std::string> ReadFileText(const std::string& path);

// The last max_bytes (or fewer) of a regular file; "" for anything else.
std::string ReadFileTail(const std::string& path, std::size_t max_bytes);

}  // namespace dst::sweep
