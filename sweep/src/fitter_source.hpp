// The version of the code that `dst fit` and `dst predict` are built from, computed
// at build time (cmake/fitter_source_hash.cmake; the file list is in
// sweep/CMakeLists.txt, DST_FITTER_VERSION_SOURCES). Fit and predict targets' stamps
// record it: a change to those sources refits, a rebuild or another compiler does not.
#pragma once

namespace dst::sweep {

// SHA-256 (hex) over the sorted "relative/path SHA256" lines of those sources.
const char* FitterSourceHash();

}  // namespace dst::sweep
