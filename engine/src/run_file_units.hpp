// The H5MD `unit` attributes of the run file (docs/run-file.md, "The unit
// attribute"): what each number measures and its unit string per control mode.
#pragma once

#include <string>

#include <hdf5.h>

#include "dst/engine/config.hpp"

namespace dst {

// What a number measures, for its H5MD `unit` attribute.
enum class Dimension { kNumber, kLength, kAngle, kTime, kRate, kVelocity, kStress, kViscosity };

// H5MD unit strings (space-separated unit symbols, each with an optional signed
// power) over dst's internal units d, eta_0 and P or f_cl. Counts, steps,
// indices and ratios are "1".
std::string UnitString(Dimension d, ControlMode mode);

// Labels datasets with the unit strings of one control mode.
struct UnitLabeller {
  ControlMode mode;
  void operator()(hid_t loc, const std::string& dataset, Dimension d) const;
};

// The dimension of every sampled observable; a new observable without an entry
// cannot be written (throws std::logic_error naming it).
Dimension ObservableDimension(const std::string& name);

}  // namespace dst
