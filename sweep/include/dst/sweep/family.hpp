// Protocol families: a family file (schemas/family.schema.json) expands into the
// runs of one curve or grid in the (J, f_cl/Pd) or (phi, rate) plane.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "dst/common/protocol.hpp"
#include "dst/sweep/config_error.hpp"
#include "dst/sweep/run_file.hpp"

namespace dst::sweep {

// The protocols and their keywords are one table shared with the fitter
// (dst/common/protocol.hpp).
using Protocol = dst::Protocol;

const char* ToString(Protocol p);  // its keyword in kProtocolKeywords

enum class WarmStart {
  kNone,
  kAlongJDescending,  // the largest J starts fresh, each smaller J from its neighbour
  kAlongJAscending,
};

inline constexpr double kNotApplicable = std::numeric_limits<double>::quiet_NaN();

// The control parameters that place a run on its family's curve; NaN where the
// protocol does not define one. Tables print these beside the measurements.
struct ControlValues {
  double J = kNotApplicable;
  double fcl = kNotApplicable;     // f_cl / (P d)
  double fcl_gd = kNotApplicable;  // f_cl / (gammadot eta0 d)
  double frictional_fraction = kNotApplicable;
  double phi_target = kNotApplicable;
  double rate = kNotApplicable;  // gammadot eta0 d / f_cl
  double D = kNotApplicable;
  double alpha = kNotApplicable;
  double J0 = kNotApplicable;
};

struct PlannedRun {
  std::string id;            // RunId(resolved.config, warm_start_from_id)
  std::string family;
  Protocol protocol = Protocol::kGrid;
  ResolvedRun resolved;      // initial.from empty when warm-started (filled at execution)
  ControlValues controls;
  std::string warm_start_from_id;  // empty: fresh start
  SourceLocation origin;     // where the values that made this run sit
  std::string origin_key;    // "values" (the product) or "points[i]" (an extra point)
  std::string label;         // "J=0.01 fcl=0.3" for progress lines
  std::string chain_key;     // the values other than J: runs sharing it form a warm-start chain
};

struct Family {
  std::string name;
  std::string file;
  Protocol protocol = Protocol::kGrid;
  WarmStart warm_start = WarmStart::kNone;
  std::vector<PlannedRun> runs;  // in dependency order: a warm start's source first
};

// The most runs one family may expand to, even with a larger --max-runs or
// max_runs: its plan (a few kB a run) must fit in memory.
inline constexpr std::size_t kHardMaxRunsPerFamily = 1'000'000;

struct ExpansionLimits {
  std::size_t max_runs = 1000;  // per family; the family file's max_runs overrides
  std::size_t command_line_max_runs = 0;  // dst make --max-runs N: wins over both; 0: not given
};

// Validates and expands a family file; every error is a ConfigError with the
// family file's line and column, raised before anything runs.
Family LoadFamilyFile(const std::string& path, const ExpansionLimits& limits = {});

}  // namespace dst::sweep
