// results/<family>/table.csv: one row per run, its control values beside the
// measured summary. The fitter reads columns by name and skips '#' lines.
#pragma once

#include <string>
#include <vector>

#include "dst/sweep/family.hpp"

namespace dst::sweep {

// The column names, in order (the second line of every table).
const std::vector<std::string>& TableColumns();

// Builds the table text from the runs' records (all must be done). Throws
// std::runtime_error naming a run whose record cannot be read.
// only_done: leave out runs without a valid done record and say so in a second
// comment line ("# partial: n of m runs done"); otherwise every run must be done.
std::string BuildFamilyTable(const std::string& results_dir, const Family& family, bool only_done = false);

// The physics version of the records an existing table was built from, when it is
// another than this dst's (0 when the table is missing, lists no run, or every run it
// lists has a record of this version or none). Run ids include the physics version,
// so after a version bump a family's runs are new ids and a --no-runs table of the
// runs done at the new version would drop every row of the old one.
int OlderPhysicsVersionOfTable(const std::string& results_dir, const std::string& table_path);

// Path of the family's table below results_dir.
std::string FamilyTablePath(const std::string& results_dir, const Family& family);

}  // namespace dst::sweep
