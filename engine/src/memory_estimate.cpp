#include "dst/engine/memory_estimate.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include <fmt/format.h>

#include "dst/engine/neighbor_list.hpp"
#include "dst/engine/run_file.hpp"
#include "dst/engine/state.hpp"
#include "sampler.hpp"

namespace dst {

namespace {

constexpr double kDouble = sizeof(double), kInt = sizeof(int), kWide = sizeof(long long);

// The run file and the checkpoint are built as an in-memory HDF5 file (core driver)
// and then copied into a byte image before the write (run_file.cpp,
// WriteRunArchive): every dataset is held twice more while a file is written, on
// top of the temporary flat copy its writer builds.
constexpr double kFileCopies = 2.0;

// Bytes per disk, free or wall. Particles (state.hpp): 15 doubles, the kind
// byte and the creation label, once in the state and once more while
// PermuteFreeDisks builds its sorted copy, with the re-sort's new index of each
// disk (disk_order.hpp) and the checkpoint's widened labels; the packing's scratch (a diameter, two orders, the grid entry with
// vector slack); the cell list's chain; rkc's Y_0 and Y_{j-2} positions (5
// doubles; the Euler move's scratch is one block's, on the stack); the checkpoint's
// 8 per-particle doubles and the kind widened to 64 bits, in the
// file's copies and its writer's widened temporary.
constexpr double kParticleArrays = 15 * kDouble + 1 + kInt;
constexpr double kPackingScratch = kDouble + 2 * kInt + 2 * kInt;
constexpr double kBytesPerDisk = 2 * kParticleArrays + kPackingScratch + kInt + 5 * kDouble +
                                 (8 * kDouble + kWide) * kFileCopies + kWide + kInt + (kWide * kFileCopies + kWide);

// Bytes per neighbour-list pair (neighbor_list.hpp, rkc.hpp): i and j grown by
// push_back (up to twice their size), their previous copies kept for the history
// merge, the history and rkc's four spring scratch arrays, the two stored normals,
// the eight PairForces arrays, the force pass's touching-pair indices (its
// geometry scratch is one block's, on the stack); the archive's contact history (i, j, xi_x, xi_y),
// the copy RefreshPairForces keeps, the springs a re-sort carries to the new
// list (ResortFreeDisks: i, j, xi_x, xi_y), and the checkpoint's history datasets (i and j
// widened) in the file's copies and the writer's widened temporaries.
constexpr double kBytesPerPair = 2 * 2 * kInt + 2 * 2 * kInt + 2 * kDouble + 2 * kDouble + 4 * kDouble +
                                 2 * kDouble + 8 * kDouble + kInt + (2 * kInt + 2 * kDouble) +
                                 2 * kDouble + (2 * kInt + 2 * kDouble) +
                                 (2 * kWide + 2 * kDouble) * kFileCopies + 2 * kWide;

// Pairs are those closer than r_i + r_j + skin: disk i's partners have their
// centres within r_i + r_max + skin <= 2 r_max + skin, where the disks' centres are
// at most 1 / (pi <r^2>) per area (area fraction <= 1, overlaps bounded by
// run.max_overlap). Half of that count per disk: each pair is listed once.
constexpr double kSkin = kRunNeighborSkin;

// A cell of the packing's grid is a std::vector<int> (its entries are the disks');
// one of the neighbour list's is an int (its chain head).
constexpr double kBytesPerPackingCell = sizeof(std::vector<int>);
constexpr double kBytesPerListCell = kInt;
constexpr double kPlacementPhi = 0.45;  // CreateRandomPacking's default

// A sample holds step, time, strain and every observable (sampler.hpp), in vectors
// grown by push_back (up to twice their size); the run file stores each observable
// with its own step and time (H5MD), in the file's copies; the steady estimates
// copy a series or two at the end (BlockAverage, From).
constexpr double kSampleValues = 3 + static_cast<double>(std::size(kObservables));
constexpr double kBytesPerSample =
    2 * kSampleValues * kDouble + (3 * std::size(kObservables) + 1) * kDouble * kFileCopies + 4 * kDouble;

// A snapshot holds x, y, theta and a frictional-contact count per disk
// (run_file.hpp); the run file's writer flattens position, angle and count
// (4 doubles, the two pushed ones with slack) and stores them in the file's copies.
constexpr double kBytesPerSnapshotDisk = 3 * kDouble + kInt + (4 + 2) * kDouble + 4 * kDouble * kFileCopies;
constexpr double kBytesPerSnapshot = 2 * sizeof(Snapshot);

// A profile bin: sum and count, and mean, relative height, sum and count in the file.
constexpr double kBytesPerBin = 2 * kDouble + 4 * kDouble * (1 + kFileCopies);

// What does not scale: the HDF5 core driver's first 1 MiB block (h5.cpp), the
// configuration, the observables' map, strings and small vectors.
constexpr double kFixedBytes = 1.0 * (1 << 20);

const RunConfig kDefaults{};

}  // namespace

double MemoryEstimate::total_bytes() const {
  double sum = kFixedBytes;
  for (const MemoryPart& p : parts) sum += p.bytes;
  return sum;
}

const MemoryPart& MemoryEstimate::largest() const {
  return *std::max_element(parts.begin(), parts.end(),
                           [](const MemoryPart& a, const MemoryPart& b) { return a.bytes < b.bytes; });
}

MemoryEstimate EstimateRunMemory(const RunConfig& c) {
  MemoryEstimate e;
  const double lx = c.system.lx, poly = c.system.polydispersity;
  const double n = c.system.n;
  const double d_max = 1.0 + poly;
  // Wall rows draw diameters (mean 1, standard deviation p / sqrt(3) < 0.6) until
  // they cover lx (packing.cpp, DrawWallRow): ~lx disks each, and beyond
  // lx + 4 sqrt(lx) + 2 only at odds below 1e-4.
  const double wall_row = lx + 4.0 * std::sqrt(lx) + 2.0;
  e.free_disks = n;
  e.wall_disks = 2.0 * wall_row;
  const double disks = e.free_disks + e.wall_disks;
  // <r^2> of diameters uniform in [1-p, 1+p]: (1 + p^2/3) / 4.
  const double mean_r2 = 0.25 * (1.0 + poly * poly / 3.0);
  const double reach = d_max + kSkin;  // 2 r_max + skin
  e.pairs = 0.5 * disks * reach * reach / mean_r2;
  e.parts.push_back({fmt::format("the {:.3g} disks ({:.3g} free, {:.3g} in the walls), their arrays and their "
                                 "{:.3g} neighbour pairs",
                                 disks, e.free_disks, e.wall_disks, e.pairs),
                     disks * kBytesPerDisk + e.pairs * kBytesPerPair,
                     {{"system.n", n, e.free_disks}, {"system.lx", lx, e.wall_disks}}});

  // The box: lx wide, as high as the loosest gap the disks reach (placement at
  // kPlacementPhi; lift-off or control.phi after it), plus the two wall rows.
  const double largest_free_area = n * M_PI * 0.25 * d_max * d_max;
  const double loosest_phi = std::min(
      kPlacementPhi, c.control.mode == ControlMode::kVolume ? c.control.phi : kLiftoffAreaFraction);
  const double disk_area = largest_free_area / loosest_phi;  // lx x the accessible height
  const double wall_area = lx * 2.0 * d_max;
  // The packing's cells are d_max wide, the list's d_max + skin; both at least one
  // row high (hence the lx / cell term).
  const double box = disk_area + wall_area;
  const double packing_cells = box / (d_max * d_max) + lx / d_max + 1.0;
  const double list_cells = box / (reach * reach) + lx / reach + 3.0;
  e.grid_cells = packing_cells + list_cells;
  e.parts.push_back({fmt::format("the cell grids over the {:.3g} d^2 box ({:.3g} cells)", box, e.grid_cells),
                     packing_cells * kBytesPerPackingCell + list_cells * kBytesPerListCell,
                     {{"system.n", n, disk_area}, {"system.lx", lx, wall_area + lx * d_max}}});

  const double gammadot = c.control.mode == ControlMode::kPressure ? c.control.J : c.control.rate;
  const double strain_cap = ShearStrainCap(c.run, gammadot);
  e.samples = strain_cap / c.run.sample_every + 2.0;
  e.parts.push_back({fmt::format("the {:.3g} samples of the observables (run.strain {} / run.sample_every {})",
                                 e.samples, c.run.strain, c.run.sample_every),
                     e.samples * kBytesPerSample,
                     {{"run.strain", c.run.strain, strain_cap / kDefaults.run.strain},
                      {"run.sample_every", c.run.sample_every, kDefaults.run.sample_every / c.run.sample_every}}});

  const bool periodic_snapshots = c.output.snapshot_every > 0;
  // The first, one per snapshot_every, and the final state.
  e.snapshots = (periodic_snapshots ? strain_cap / c.output.snapshot_every : 0.0) + 2.0;
  std::vector<MemoryPart::Driver> snapshot_drivers = {
      {"system.n", n, e.free_disks / kDefaults.system.n}, {"system.lx", lx, lx / kDefaults.system.lx}};
  if (periodic_snapshots) {
    snapshot_drivers.push_back({"run.strain", c.run.strain, strain_cap / kDefaults.run.strain});
    snapshot_drivers.push_back({"output.snapshot_every", c.output.snapshot_every,
                                kDefaults.output.snapshot_every / c.output.snapshot_every});
  }
  e.parts.push_back({fmt::format("the {:.3g} particle snapshots of {:.3g} disks", e.snapshots, disks),
                     e.snapshots * (disks * kBytesPerSnapshotDisk + kBytesPerSnapshot), snapshot_drivers});

  const double bins = c.output.velocity_bins;
  e.parts.push_back({fmt::format("the {} velocity-profile bins", c.output.velocity_bins), bins * kBytesPerBin,
                     {{"output.velocity_bins", bins, bins}}});
  return e;
}

double PhysicalMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page_size = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page_size <= 0) return 0.0;
  return static_cast<double>(pages) * static_cast<double>(page_size);
}

std::string FormatBytes(double bytes) {
  static constexpr const char* kUnits[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB"};
  double v = bytes;
  std::size_t unit = 0;
  while (v >= 1024.0 && unit + 1 < std::size(kUnits)) {
    v /= 1024.0;
    ++unit;
  }
  if (v >= 1024.0 || !std::isfinite(v)) return fmt::format("{:.3g} bytes", bytes);
  return unit == 0 ? fmt::format("{:.0f} bytes", v) : fmt::format("{:.3g} {}", v, kUnits[unit]);
}

bool FitsInMemory(const RunConfig& config, double budget_bytes, std::string* why) {
  if (budget_bytes <= 0) return true;
  const MemoryEstimate e = EstimateRunMemory(config);
  const double total = e.total_bytes();
  if (total <= budget_bytes) return true;
  if (why) {
    const MemoryPart& part = e.largest();
    const auto driver = std::max_element(
        part.drivers.begin(), part.drivers.end(),
        [](const MemoryPart::Driver& a, const MemoryPart::Driver& b) { return a.growth < b.growth; });
    const bool raise = std::string(driver->key) == "run.sample_every" ||
                       std::string(driver->key) == "output.snapshot_every";
    *why = fmt::format("{}: {}: a run would need {} of memory, {} alone {}; this machine has {}: {} {}", driver->key,
                       driver->value, FormatBytes(total), part.what, FormatBytes(part.bytes),
                       FormatBytes(budget_bytes), raise ? "raise" : "lower", driver->key);
  }
  return false;
}

}  // namespace dst
