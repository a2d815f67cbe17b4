// results/<family>/table.csv: one row per run, its control values beside the
// measured summary, as plain CSV (the header is the first line, no comment lines:
// pandas.read_csv, numpy.genfromtxt(names=True) and csv.DictReader read it as is).
// Beside it, results/<family>/table.json (schemas/table.schema.json, in the spirit of
// CSVW) gives each column's unit, description and type, and whether the table is
// partial. Tables written before issue 22 carry both in leading '#' lines instead;
// every reader accepts both layouts.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dst/sweep/family.hpp"

namespace dst::sweep {

inline constexpr const char* kTableSchema = "dst.table";
inline constexpr int kTableSchemaVersion = 1;

// What a column holds, as table.json says it (CSVW's datatypes, numpy's names).
enum class ColumnType { kString, kFloat64, kInt64 };
const char* ToString(ColumnType type);

// One column of a family table: the single source of the header and of table.json.
struct TableColumn {
  std::string name;
  std::string unit;         // "1" dimensionless, "" text, else the unit ("eta0", ...)
  std::string description;  // what the value is
  ColumnType type;
};

// The columns, in the order of the CSV.
const std::vector<TableColumn>& TableColumnSpecs();
// Their names, in order (the first line of every table).
const std::vector<std::string>& TableColumns();

// A family's table: the CSV text and its table.json text.
struct FamilyTable {
  std::string csv;
  std::string metadata;  // table.json
};

// Runs that differ only in system.seed are replicas of one state point: one row of
// a table, and the first place dst make -n looks for what a run to do will cost.
// The key: the canonical YAML with the seed zeroed. A warm-started run's config has
// initial.from empty (its source is filled in at execution), so replica chains,
// whose sources differ, share it too.
std::string ReplicaKey(dst::RunConfig config);

// Builds the table from the runs' records (all must be done). Throws
// std::runtime_error naming a run whose record cannot be read.
// only_done: leave out runs without a valid done record and say so in table.json
// ("partial": true, "runs_done" of "runs_total"); otherwise every run must be done.
FamilyTable BuildFamilyTable(const std::string& results_dir, const Family& family, bool only_done = false);

// Writes table.csv, then table.json, each atomically and only when its content
// changed. table.json names the SHA-256 of the CSV it describes ("table_sha256"): a
// pair torn by a crash between the two renames is detectable, and the next dst make
// rewrites it. Returns whether either file changed.
bool WriteFamilyTable(const std::string& table_path, const FamilyTable& table);

// The physics version of the records an existing table was built from, when it is
// another than this dst's (0 when the table is missing, lists no run, or every run it
// lists has a record of this version or none). Run ids include the physics version,
// so after a version bump a family's runs are new ids and a --no-runs table of the
// runs done at the new version would drop every row of the old one. Reads both
// layouts (leading '#' lines are skipped).
int OlderPhysicsVersionOfTable(const std::string& results_dir, const std::string& table_path);

// A table kept by OlderPhysicsVersionOfTable in the layout with leading '#' lines,
// rewritten header-first with its table.json: the same header and rows, byte for
// byte, and runs_done/runs_total from the rows' replica counts. nullopt when the
// table is missing, header-first already, or has other columns than this dst's.
std::optional<FamilyTable> KeptTableInCurrentLayout(const std::string& table_path, const std::string& family,
                                                    int older_physics_version);

// Path of the family's table below results_dir, and of its table.json beside it.
std::string FamilyTablePath(const std::string& results_dir, const Family& family);
std::string TableMetadataPath(const std::string& table_path);

}  // namespace dst::sweep
