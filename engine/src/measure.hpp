// Measurements in the central band, which excludes `excluded_layers` mean
// diameters next to each wall surface (the paper excludes five layers).
#pragma once

#include <vector>

#include "dst/engine/neighbor_list.hpp"
#include "dst/engine/state.hpp"

namespace dst {

struct Band {
  double y_lo = 0.0, y_hi = 0.0;
  double height() const { return y_hi - y_lo; }
};
Band CentralBand(const SystemState& s, double excluded_layers);

// Area of a disk of radius r (centre at height 0) lying below the line y = h.
double DiskAreaBelow(double r, double h);
// Fraction of the segment [y0, y0 + dy] lying inside the band.
double SegmentFractionInside(double y0, double dy, const Band& band);

struct BandSample {
  double phi = 0.0;        // disk area inside the band / band area
  double sigma_xy = 0.0;   // contact-virial shear stress (positive resists the shear)
  double sigma_yy = 0.0;   // contact-virial normal stress, compression positive
  double sigma_xx = 0.0;
  double chi_f = 0.0;      // frictional contacts / contacts (contact point in the band)
  // The same contacts weighted by their normal force: the share of the contact
  // normal force that frictional contacts carry. In a binary mix frictional
  // contacts are a random subset (chi_f_force ~ chi_f); under the CLM they are the
  // strongest ones (chi_f_force > chi_f), which is why chi_f alone does not make a
  // CLM suspension comparable to a binary one (docs/physics.md, "chi_f_force").
  double chi_f_force = 0.0;
  double z = 0.0;          // contacts per disk centred in the band
  double sliding = 0.0;    // fraction of frictional contacts at the Coulomb limit
  double mean_overlap = 0.0, max_overlap = 0.0;  // all touching pairs, in d
  double velocity_slope = 0.0;  // least-squares d v_x/d y over disks in the band
  double wall_shear = 0.0;      // x force on the top wall per length
  double wall_normal = 0.0;     // y force on the top wall per length
  double gap = 0.0;
  long contacts = 0, disks = 0;
};

BandSample MeasureBand(const SystemState& s, const NeighborList& list, double kn,
                       double excluded_layers);

// Per-disk number of frictional contacts (for snapshots and figures).
std::vector<int> FrictionalContactCounts(const SystemState& s, const NeighborList& list);

// Adds v_x of each free disk to the bin of its relative height in the gap.
void AccumulateVelocityProfile(const SystemState& s, std::vector<double>& sum,
                               std::vector<double>& count);

}  // namespace dst
