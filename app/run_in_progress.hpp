// A run file with its summary, finished or in progress (dst show, dst show --blocking).
#pragma once

#include <string>

#include "dst/engine/run_file.hpp"

namespace dst::app {

// The run file at path with its summary: a finished run.h5's own, or for a
// checkpoint.h5 (a run in progress) the summary it would report if it ended there
// (SummaryIfEndedNow, with the configuration the checkpoint carries, validated as a
// run file is). *in_progress, when given, says which. Throws with the file's name on
// a bad file.
RunArchive ReadRunWithSummary(const std::string& path, bool* in_progress = nullptr);

}  // namespace dst::app
