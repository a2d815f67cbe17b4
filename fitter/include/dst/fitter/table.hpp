// CSV tables read by the fitter. The fitter knows no engine: every input is a
// table with a header line of column names, numeric cells, and optional comment
// lines starting with '#', which are skipped. The sweep writes plain CSV (header
// first, units in table.json beside it); tables written before issue 22 open with a
// units line and maybe a '# partial' line, and read the same.
//
// Errors name the place: "TABLE.csv:LINE:COL: column: message", with 1-based
// line and character column, so a user can jump straight to the bad cell.
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dst::fitter {

// Thrown for any rejected table; what() is the full "file:line:col: ..." text.
class TableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where one cell came from, for error messages raised after parsing
// (e.g. a negative viscosity found by the fitter).
struct CellPlace {
  std::size_t line = 0;    // 1-based line in the file
  std::size_t column = 0;  // 1-based character column where the cell starts
  // Blanks around the cell's text (kept trimmed): a number must fill its cell, as
  // in run files (' 1.0' is refused; sweep/src/yaml_scalar.cpp).
  bool padded = false;
};

// How readers treat rows with an invalid required cell (NaN, out of range):
// by default the first one is an error; with skip_invalid_rows the row is
// dropped and its message recorded (the sweep writes "nan" for failed runs).
struct RowPolicy {
  bool skip_invalid_rows = false;
  std::vector<std::string>* skipped = nullptr;  // receives one message per dropped row
};

class Table {
 public:
  // Reads and parses the whole file. Cells that are not numbers are kept as
  // NaN with their text; only columns actually requested must be numeric.
  static Table Read(const std::string& path);
  // Parses text already in memory; `path` is only used in messages.
  static Table Parse(const std::string& text, const std::string& path);

  const std::string& path() const { return path_; }
  std::size_t rows() const { return cells_.size(); }
  const std::vector<std::string>& column_names() const { return names_; }
  bool HasColumn(const std::string& name) const;

  // Index of a column or TableError "path:HEADER_LINE:1: column 'name': missing".
  std::size_t RequireColumn(const std::string& name) const;

  // The numeric values of a column; any cell that is not a finite number is a
  // TableError naming its line and column.
  std::vector<double> NumericColumn(const std::string& name) const;
  // Same, but empty cells / NaN are allowed (returned as NaN): for optional
  // error columns like eta_err.
  std::vector<double> NumericColumnAllowMissing(const std::string& name) const;
  // The raw text of a column (for grouping by label).
  std::vector<std::string> TextColumn(const std::string& name) const;

  const std::string& CellText(std::size_t row, const std::string& column) const;
  // A validation message for a cell that is not finite ("'nan' is not a finite
  // number") or fails its constraint ("-3 must be > 0"), or nullopt if fine.
  std::optional<std::string> CheckCell(std::size_t row, const std::string& column, double value, bool ok,
                                        const std::string& constraint) const;

  // Keeps the rows whose flag is true (a row filter chosen by the caller, e.g. a J
  // range); line numbers in later messages stay those of the file.
  void RetainRows(const std::vector<bool>& keep);

  CellPlace Place(std::size_t row, std::size_t column) const;
  // "path:line:col: column 'name': message" for a cell.
  std::string CellMessage(std::size_t row, const std::string& column,
                           const std::string& message) const;

 private:
  // TableError when the cell has blanks around its text (CellPlace::padded).
  void RequireUnpadded(std::size_t row, std::size_t column) const;

  std::string path_;
  std::size_t header_line_ = 1;
  std::vector<std::string> names_;
  std::vector<std::vector<std::string>> cells_;
  std::vector<std::vector<CellPlace>> places_;
};

}  // namespace dst::fitter
