// The /observables group of a run file: the sampled series (H5MD time-dependent
// elements), the velocity profile of the measured window and its per-block sums
// (docs/run-file.md). Internal to the engine; run_file.cpp writes and reads the rest.
#pragma once

#include <string>
#include <vector>

#include <hdf5.h>

#include "dst/engine/run_file.hpp"
#include "run_file_units.hpp"

namespace dst {

// H5MD time-dependent element: {step, time, value}, value of shape dims (1-D when empty).
void WriteElement(hid_t parent, const std::string& name, const std::vector<long long>& step,
                  const std::vector<double>& time, const std::vector<double>& value,
                  const std::vector<hsize_t>& dims, Dimension value_dimension, const UnitLabeller& unit);

void WriteObservables(hid_t file, const RunArchive& a, const UnitLabeller& unit);

// The series and the profile's sums (all samples, and per block where the file has them).
void ReadObservables(hid_t file, RunArchive* a);

}  // namespace dst
