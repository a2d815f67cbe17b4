// Small file helpers: atomic writes (write a temporary beside, then rename, so a
// reader never sees half a file) and whole-file reads.
#pragma once

#include <optional>
#include <string>

namespace dst::sweep {

// Writes text to path via path.tmp.<pid> + rename; creates missing parent folders.
void WriteFileAtomically(const std::string& path, const std::string& text);

// Writes only when the content differs, so unchanged outputs keep their mtime.
// Returns true if the file was (re)written.
bool UpdateFileAtomically(const std::string& path, const std::string& text);

std::optional<std::string> ReadFileText(const std::string& path);

}  // namespace dst::sweep
