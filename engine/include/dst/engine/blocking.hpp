// The blocking analysis behind every error of a run's summary (Flyvbjerg &
// Petersen, J. Chem. Phys. 91, 461 (1989)), level by level: what `dst show
// --blocking` prints, so a user can see why an error has not converged and how
// much longer a run would have to be.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "dst/engine/run_file.hpp"

namespace dst {

// A plateau counts only where the level after it still has this many blocks: with
// fewer, the level's own uncertainty is so large that any rise passes by chance.
inline constexpr std::size_t kMinPlateauBlocks = 16;

struct BlockingLevel {
  std::size_t block_size = 1;  // samples per block
  std::size_t blocks = 0;
  double se = 0.0;             // standard error of the mean from these blocks
  double se_err = 0.0;         // its own uncertainty, se / sqrt(2 (blocks - 1))
};

struct BlockingCurve {
  std::size_t samples = 0;
  std::vector<BlockingLevel> levels;  // pairwise blocking until fewer than 4 blocks
  // The first level whose successor rises by no more than its own se_err (or the
  // last level when none does), and whether the level after it keeps
  // kMinPlateauBlocks blocks: the Estimate's `converged`.
  std::size_t plateau = 0;
  bool plateau_found = false;
  bool converged = false;
  // The samples from which a plateau at that level counts as converged,
  // kMinPlateauBlocks << (plateau + 1): where the curve levelled off too late, how
  // long the series must be; where it never did, a lower bound (it may rise further).
  std::size_t samples_needed = 0;
  // The Estimate's error: the plateau's, never below the largest se of a level with
  // at least kMinPlateauBlocks blocks. Fewer than 4 samples: infinity.
  double err = std::numeric_limits<double>::infinity();
};

BlockingCurve AnalyseBlocking(const std::vector<double>& x);

// The blocking curve of one estimate of a finished run's summary, over the samples
// it averaged (from its summary's transient_strain on): "mu" is the ratio
// <sigma_xy>/<pressure> (its delta-method linearised series, as the summary's),
// any other name a series of /observables ("phi", "eta", "chi_f", "z", ...).
// Throws naming the observable when the run has no such series or no summary.
BlockingCurve MeasuredBlocking(const RunArchive& run, const std::string& name);

}  // namespace dst
