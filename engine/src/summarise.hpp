// The run's summary from its archive: the transient, the blocking estimates and the
// drift tests over the series, as a finished run reports them (simulation.cpp) and
// as a checkpoint would if its run ended there (SummaryIfEndedNow, simulation.hpp).
#pragma once

#include <string>

#include "dst/engine/config.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/engine/simulation.hpp"
#include "dst/engine/summary.hpp"

namespace dst {

// A run that reached its end (completed, target error reached) but measured nothing
// is reported as kNoMeasurement with the reason and no numbers. wall_seconds and
// cpu_seconds are the run's times so far, over all its sessions.
RunSummary SummariseArchive(const RunArchive& archive, const RunConfig& config, const Units& units, Termination t,
                            const std::string& message, double wall_seconds, double cpu_seconds);

}  // namespace dst
