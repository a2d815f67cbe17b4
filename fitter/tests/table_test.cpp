#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "dst/fitter/binary_fit.hpp"
#include "dst/fitter/divergence_fit.hpp"
#include "dst/fitter/hash.hpp"
#include "dst/fitter/table.hpp"

using namespace dst::fitter;

namespace {
std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const TableError& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST(Table, ReadsCommentsAndHeader) {
  const auto t = Table::Parse("# units: eta in eta0\ngroup, phi ,eta\n0,0.7,10\n# mid comment\n1,0.71,12\n", "T.csv");
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.column_names()[1], "phi");
  EXPECT_DOUBLE_EQ(t.NumericColumn("eta")[1], 12.0);
}

// dst make writes plain CSV (header first, issue 22); tables written before it open
// with a units line (and some a '# partial' line). The fitter reads both to the same
// columns and values; messages name the file's own line numbers. The committed table
// is plain now; its old layout is rebuilt here as the writer of physics version 3 made it.
TEST(Table, ReadsTheCommittedOldLayoutAndThePlainLayoutAlike) {
  const std::string committed = std::string(DST_SOURCE_DIR) + "/results/paper_binary/table.csv";
  const Table plain = Table::Read(committed);
  std::ifstream in(committed);
  std::string plain_text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(plain_text.empty());
  ASSERT_NE(plain_text[0], '#') << "results/paper_binary/table.csv should be plain CSV (header first)";
  const std::string old_text =
      "# J = eta0*gammadot/P; fcl = f_cl/(P d); eta = sigma_xy/(eta0*gammadot) in eta0\n"
      "# partial: 3 of 9 runs done (dst make --no-runs)\n" +
      plain_text;
  const Table old_layout = Table::Parse(old_text, "table.csv");
  EXPECT_EQ(plain.column_names(), old_layout.column_names());
  ASSERT_EQ(plain.rows(), old_layout.rows());
  EXPECT_GT(plain.rows(), 10u);
  const auto a = plain.NumericColumn("eta"), b = old_layout.NumericColumn("eta");
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << i;
  EXPECT_EQ(plain.TextColumn("run_id"), old_layout.TextColumn("run_id"));
  EXPECT_EQ(plain.Place(0, 0).line, 2u);
  EXPECT_EQ(old_layout.Place(0, 0).line, 4u);
}

// Each bad cell of a binary table is refused with file:line:column, the column's
// name, the value and the constraint it breaks.
TEST(Table, BadBinaryCellsNameFileLineColumnAndConstraint) {
  const struct {
    const char* csv;
    const char* file;
    const char* message;
  } cases[] = {
      {"group,chi_f,eta\n0,0,1\n", "TABLE.csv", "TABLE.csv:1:1: column 'phi': missing"},
      {"group,chi_f,phi,eta\n0,0,0.7,10\n0,0,0.71,nan\n", "T.csv",
       "T.csv:3:10: column 'eta': 'nan' is not a finite number"},
      {"group,chi_f,phi,eta\n0,0,0.7,-3\n", "T.csv", "T.csv:2:9: column 'eta': -3 must be > 0 (log eta is fitted)"},
      {"group,chi_f,phi,eta\n0,0,abc,3\n", "T.csv", "T.csv:2:5: column 'phi': 'abc' is not a number"},
  };
  for (const auto& c : cases) {
    const auto t = Table::Parse(c.csv, c.file);
    EXPECT_EQ(ErrorOf([&] { ReadBinaryGroups(t, ""); }), c.message) << c.csv;
  }
}

TEST(Table, WrongFieldCountRejected) {
  EXPECT_EQ(ErrorOf([] { Table::Parse("a,b\n1,2,3\n", "T.csv"); }), "T.csv:2:1: row: has 3 fields, header has 2");
}

TEST(Table, EmptyFileRejected) {
  EXPECT_EQ(ErrorOf([] { Table::Parse("# only a comment\n", "T.csv"); }), "T.csv:1:1: header: no header line (empty table)");
}

TEST(Table, SweepFormatGroupsByFrictionalFraction) {
  const std::string text =
      "# units: phi [-], eta [eta0], J [-]\n"
      "frictional_fraction,J,J_err,chi_f,chi_f_err,phi,phi_err,eta,eta_err,mu\n"
      "0.5,1e-3,0,0.4,0.01,0.80,0.001,100,3,0.3\n"
      "0.5,1e-2,0,0.4,0.01,0.78,0.001,50,,0.3\n"
      "1,1e-3,0,1,0.01,0.76,0.001,90,3,0.4\n";
  const auto t = Table::Parse(text, "sweep.csv");
  const auto groups = ReadBinaryGroups(t, "");
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].label, "0.5");
  EXPECT_EQ(groups[0].points.size(), 2u);
  EXPECT_TRUE(std::isnan(groups[0].points[1].eta_err));  // empty eta_err is "no error"
  EXPECT_EQ(ResolveGroupColumn(t, ""), "frictional_fraction");
}

TEST(Hash, Fnv1a64KnownVectors) {
  // Test vectors from the FNV reference implementation.
  EXPECT_EQ(Fnv1a64Hex(""), "cbf29ce484222325");
  EXPECT_EQ(Fnv1a64Hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(Fnv1a64Hex("foobar"), "85944171f73967e8");
}

TEST(Table, SkipInvalidRowsDropsAndRecords) {
  const auto t = Table::Parse("group,chi_f,phi,eta\n0,0,0.7,10\n0,0,0.71,nan\n0,0,0.72,inf\n0,0,0.73,12\n", "T.csv");
  std::vector<std::string> skipped;
  const auto groups = ReadBinaryGroups(t, "", {true, &skipped});
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].points.size(), 2u);
  ASSERT_EQ(skipped.size(), 2u);
  EXPECT_EQ(skipped[0], "T.csv:3:10: column 'eta': 'nan' is not a finite number");
  EXPECT_EQ(skipped[1], "T.csv:4:10: column 'eta': 'inf' is not a finite number");
  // Garbage text is never skipped: the table itself is broken.
  const auto bad = Table::Parse("group,chi_f,phi,eta\n0,0,0.7,ten\n", "B.csv");
  EXPECT_THROW(ReadBinaryGroups(bad, "", {true, &skipped}), TableError);
}

TEST(Table, RetainRowsKeepsFileLinesInMessages) {
  auto t = Table::Parse("group,J,phi,eta\n0,0.1,0.7,10\n0,0.01,0.71,nan\n0,0.001,0.72,12\n", "T.csv");
  t.RetainRows({false, true, true});
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.NumericColumn("J"), (std::vector<double>{0.01, 0.001}));
  // the NaN row keeps its file line (3) in the message
  EXPECT_THROW(
      {
        try {
          t.NumericColumn("eta");
        } catch (const TableError& e) {
          EXPECT_NE(std::string(e.what()).find("T.csv:3:"), std::string::npos) << e.what();
          throw;
        }
      },
      TableError);
}

// Rows kept before the first dropped one stay in place; moving a row onto
// itself emptied it (`dst fit binary --max-J` crashed when the first rows were kept).
TEST(Table, RetainRowsKeepsLeadingAndAllRows) {
  const std::string csv = "group,J,phi,eta\n0,0.001,0.72,12\n0,0.01,0.71,11\n0,0.1,0.7,10\n";
  auto prefix = Table::Parse(csv, "T.csv");
  prefix.RetainRows({true, true, false});
  EXPECT_EQ(prefix.NumericColumn("J"), (std::vector<double>{0.001, 0.01}));
  EXPECT_EQ(prefix.TextColumn("group"), (std::vector<std::string>{"0", "0"}));
  auto all = Table::Parse(csv, "T.csv");
  all.RetainRows({true, true, true});
  EXPECT_EQ(all.NumericColumn("eta"), (std::vector<double>{12, 11, 10}));
}

// A group that cannot be fitted names its worst row (issue 21): one eta of 1e308
// among points on the law eta = (0.8 - phi)^-2 stops the solver, and an eta_err of
// 1e-300 makes its point's weight overflow. Either message gives file, line and run.
namespace {
std::string OutlierTable(const std::string& bad_eta, const std::string& bad_eta_err) {
  std::string text = "run_id,group,chi_f,phi,eta,eta_err\n";
  const double phis[] = {0.70, 0.72, 0.74, 0.75, 0.76, 0.77, 0.78};
  for (int i = 0; i < 7; ++i) {
    const double eta = std::pow(0.8 - phis[i], -2.0);
    const bool bad = i == 3;  // line 5 of the file
    text += fmt::format("r{},0.5,0.4,{},{},{}\n", i, phis[i], bad ? bad_eta : fmt::format("{:.17g}", eta),
                        bad ? bad_eta_err : fmt::format("{:.17g}", 0.01 * eta));
  }
  return text;
}
}  // namespace

TEST(Table, UnfittableGroupNamesItsWorstRow) {
  const auto huge = ReadBinaryGroups(Table::Parse(OutlierTable("1e308", "1"), "T.csv"), "");
  ASSERT_EQ(huge.size(), 1u);
  const GroupFit fit = FitDivergence("0.5", 0.4, 0.0, huge[0].points, {});
  EXPECT_FALSE(fit.determined);
  EXPECT_NE(fit.reason.find("T.csv:5 (run r3)"), std::string::npos) << fit.reason;
  EXPECT_NE(fit.reason.find("eta = 1e+308"), std::string::npos) << fit.reason;

  const auto tiny = ReadBinaryGroups(Table::Parse(OutlierTable("44.44", "1e-300"), "T.csv"), "");
  const GroupFit tiny_fit = FitDivergence("0.5", 0.4, 0.0, tiny[0].points, {});
  EXPECT_FALSE(tiny_fit.determined);
  EXPECT_NE(tiny_fit.reason.find("weight of a point overflows: T.csv:5 (run r3)"), std::string::npos)
      << tiny_fit.reason;

  // The same table without the outlier fits: the message above is the outlier's doing.
  const auto clean = ReadBinaryGroups(Table::Parse(OutlierTable("44.444444444444443", "0.44"), "T.csv"), "");
  EXPECT_TRUE(FitDivergence("0.5", 0.4, 0.0, clean[0].points, {}).determined);
}
