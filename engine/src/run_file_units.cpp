#include "run_file_units.hpp"

#include <map>
#include <stdexcept>

#include "h5.hpp"

namespace dst {

std::string UnitString(Dimension d, ControlMode mode) {
  const bool pressure = mode == ControlMode::kPressure;
  switch (d) {
    case Dimension::kNumber: return "1";
    case Dimension::kLength: return "d";
    case Dimension::kAngle: return "rad";
    case Dimension::kTime: return pressure ? "eta_0 P-1" : "eta_0 d f_cl-1";
    case Dimension::kRate: return pressure ? "P eta_0-1" : "f_cl eta_0-1 d-1";
    case Dimension::kVelocity: return pressure ? "d P eta_0-1" : "f_cl eta_0-1";
    case Dimension::kStress: return pressure ? "P" : "f_cl d-1";
    case Dimension::kViscosity: return "eta_0";
  }
  throw std::logic_error("UnitString: unknown dimension");
}

void UnitLabeller::operator()(hid_t loc, const std::string& dataset, Dimension d) const {
  h5::DatasetUnit(loc, dataset, UnitString(d, mode));
}

Dimension ObservableDimension(const std::string& name) {
  static const std::map<std::string, Dimension> kDimensions = {
      {"strain", Dimension::kNumber},           {"phi", Dimension::kNumber},
      {"eta", Dimension::kViscosity},           {"mu", Dimension::kNumber},
      {"sigma_xy", Dimension::kStress},         {"pressure", Dimension::kStress},
      {"sigma_xx", Dimension::kStress},         {"chi_f", Dimension::kNumber},
      {"chi_f_force", Dimension::kNumber},      {"z", Dimension::kNumber},
      {"sliding_fraction", Dimension::kNumber}, {"mean_overlap", Dimension::kLength},
      {"max_overlap", Dimension::kLength},      {"velocity_slope", Dimension::kNumber},  // over gammadot
      {"wall_shear_stress", Dimension::kStress}, {"wall_normal_stress", Dimension::kStress},
      {"gap", Dimension::kLength},
  };
  const auto it = kDimensions.find(name);
  if (it == kDimensions.end()) throw std::logic_error("observable '" + name + "' has no unit (run_file_units.cpp)");
  return it->second;
}

}  // namespace dst
