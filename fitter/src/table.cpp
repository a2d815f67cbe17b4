#include "dst/fitter/table.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <charconv>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>

namespace dst::fitter {
namespace {

std::string Trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

// Splits one line at commas, recording the 1-based character column of each
// field's first non-blank character. Quoting is not supported: the tables we
// read are numeric, and a quote is reported instead of silently misparsed.
struct Field {
  std::string text;
  std::size_t column;
  bool padded;  // blanks before or after a non-empty text
};
std::vector<Field> SplitLine(const std::string& line) {
  std::vector<Field> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    const auto end = comma == std::string::npos ? line.size() : comma;
    const std::string raw = line.substr(start, end - start);
    const auto lead = raw.find_first_not_of(" \t");
    const std::size_t col = start + 1 + (lead == std::string::npos ? 0 : lead);
    const std::string text = Trim(raw);
    fields.push_back({text, col, !text.empty() && text.size() != raw.size()});
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

bool IsBlankOrComment(const std::string& line) {
  const std::string t = Trim(line);
  return t.empty() || t[0] == '#';
}

// Strict number parse, the run loader's rules (sweep/src/yaml_scalar.cpp): the
// whole cell is a decimal number, [-+]?(.d+|d+(.d*)?)([eE][-+]?d+)?, or a word for
// NaN or infinity (which CheckCell then names). strtod's extras are refused: hex
// (0x1p3), blanks around the digits, "infinity" spelled in parts. A value beyond
// the double range is infinite (named as not finite); below it, a subnormal such
// as 4.9e-324 is a valid number, and what underflows even those is 0.
bool ParseDouble(const std::string& text, double& out) {
  static const std::regex kDecimal("[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?");
  static const std::regex kNonFinite("[-+]?(inf|infinity|nan)", std::regex::icase);
  if (std::regex_match(text, kNonFinite)) {
    const bool negative = text[0] == '-';
    const bool is_nan = std::tolower(static_cast<unsigned char>(text.back())) == 'n';  // nan, not inf(inity)
    out = is_nan ? std::numeric_limits<double>::quiet_NaN()
                 : (negative ? -1.0 : 1.0) * std::numeric_limits<double>::infinity();
    return true;
  }
  if (!std::regex_match(text, kDecimal)) return false;
  const char* first = text.data();
  const char* last = first + text.size();
  if (*first == '+') ++first;  // from_chars takes '-' but not '+'
  const auto [ptr, ec] = std::from_chars(first, last, out);
  if (ec == std::errc::result_out_of_range) {
    // Out of range both ways: decide by the exponent's sign, as the run loader does.
    const auto e = text.find_first_of("eE");
    const bool underflow = e != std::string::npos && text[e + 1] == '-';
    const double magnitude = underflow ? 0.0 : std::numeric_limits<double>::infinity();
    out = text[0] == '-' ? -magnitude : magnitude;
    return true;
  }
  return ec == std::errc() && ptr == last;
}

}  // namespace

Table Table::Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TableError(fmt::format("{}:1:1: file: cannot open for reading", path));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return Parse(buffer.str(), path);
}

Table Table::Parse(const std::string& text, const std::string& path) {
  Table table;
  table.path_ = path;
  std::istringstream in(text);
  std::string line;
  std::size_t line_number = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF files: the ending, not padding
    if (IsBlankOrComment(line)) continue;
    if (line.find('"') != std::string::npos)
      throw TableError(fmt::format("{}:{}:{}: csv: quoted fields are not supported", path,
                                   line_number, line.find('"') + 1));
    auto fields = SplitLine(line);
    if (!have_header) {
      have_header = true;
      table.header_line_ = line_number;
      for (const auto& f : fields) {
        if (f.text.empty())
          throw TableError(fmt::format("{}:{}:{}: header: empty column name", path,
                                       line_number, f.column));
        for (const auto& existing : table.names_)
          if (existing == f.text)
            throw TableError(fmt::format("{}:{}:{}: column '{}': duplicated in header", path,
                                         line_number, f.column, f.text));
        table.names_.push_back(f.text);
      }
      continue;
    }
    if (fields.size() != table.names_.size())
      throw TableError(fmt::format("{}:{}:1: row: has {} fields, header has {}", path,
                                   line_number, fields.size(), table.names_.size()));
    std::vector<std::string> row;
    std::vector<CellPlace> places;
    for (const auto& f : fields) {
      row.push_back(f.text);
      places.push_back({line_number, f.column, f.padded});
    }
    table.cells_.push_back(std::move(row));
    table.places_.push_back(std::move(places));
  }
  if (!have_header) throw TableError(fmt::format("{}:1:1: header: no header line (empty table)", path));
  return table;
}

bool Table::HasColumn(const std::string& name) const {
  for (const auto& n : names_)
    if (n == name) return true;
  return false;
}

std::size_t Table::RequireColumn(const std::string& name) const {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return i;
  throw TableError(fmt::format("{}:{}:1: column '{}': missing", path_, header_line_, name));
}

const std::string& Table::CellText(std::size_t row, const std::string& column) const {
  return cells_.at(row).at(RequireColumn(column));
}

std::optional<std::string> Table::CheckCell(std::size_t row, const std::string& column, double value, bool ok,
                                             const std::string& constraint) const {
  if (!std::isfinite(value))
    return CellMessage(row, column, fmt::format("'{}' is not a finite number", CellText(row, column)));
  if (!ok) return CellMessage(row, column, fmt::format("{} {}", value, constraint));
  return std::nullopt;
}

CellPlace Table::Place(std::size_t row, std::size_t column) const { return places_.at(row).at(column); }

std::string Table::CellMessage(std::size_t row, const std::string& column,
                                const std::string& message) const {
  const auto c = RequireColumn(column);
  const auto p = Place(row, c);
  return fmt::format("{}:{}:{}: column '{}': {}", path_, p.line, p.column, column, message);
}

void Table::RequireUnpadded(std::size_t row, std::size_t column) const {
  if (!places_.at(row).at(column).padded) return;
  throw TableError(CellMessage(row, names_.at(column),
                                fmt::format("'{}' has blanks around it: a number must fill its cell",
                                            cells_[row][column])));
}

std::vector<double> Table::NumericColumn(const std::string& name) const {
  const auto c = RequireColumn(name);
  std::vector<double> values(rows());
  for (std::size_t r = 0; r < rows(); ++r) {
    const std::string& cell = cells_[r][c];
    RequireUnpadded(r, c);
    if (!ParseDouble(cell, values[r]))
      throw TableError(CellMessage(r, name, fmt::format("'{}' is not a number", cell)));
    if (!std::isfinite(values[r]))
      throw TableError(CellMessage(r, name, fmt::format("'{}' is not a finite number", cell)));
  }
  return values;
}

std::vector<double> Table::NumericColumnAllowMissing(const std::string& name) const {
  const auto c = RequireColumn(name);
  std::vector<double> values(rows(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t r = 0; r < rows(); ++r) {
    const std::string& cell = cells_[r][c];
    if (cell.empty() || cell == "nan" || cell == "NaN" || cell == "NA") continue;
    RequireUnpadded(r, c);
    if (!ParseDouble(cell, values[r]))
      throw TableError(CellMessage(r, name, fmt::format("'{}' is not a number", cell)));
  }
  return values;
}

std::vector<std::string> Table::TextColumn(const std::string& name) const {
  const auto c = RequireColumn(name);
  std::vector<std::string> values;
  values.reserve(rows());
  for (const auto& row : cells_) values.push_back(row[c]);
  return values;
}

void Table::RetainRows(const std::vector<bool>& keep) {
  if (keep.size() != cells_.size()) throw std::logic_error("RetainRows: one flag per row");
  std::size_t out = 0;
  for (std::size_t r = 0; r < cells_.size(); ++r) {
    if (!keep[r]) continue;
    if (out != r) {  // a self-move would empty the row
      cells_[out] = std::move(cells_[r]);
      places_[out] = std::move(places_[r]);
    }
    ++out;
  }
  cells_.resize(out);
  places_.resize(out);
}

}  // namespace dst::fitter
