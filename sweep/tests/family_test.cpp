#include "dst/sweep/family.hpp"

#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "identity.hpp"
#include "schema_validator.hpp"
#include "test_support.hpp"

namespace dst::sweep {
namespace {

using testing::ScratchDir;

// The family schema's protocol enum is the protocol table (dst/common/protocol.hpp),
// row by row, and ToString is the table's keyword: a protocol added to one and
// not the other fails here.
TEST(FamilySchema, ProtocolEnumIsTheProtocolTable) {
  const nlohmann::json& schema = EmbeddedSchemaJson("family.schema.json");
  std::vector<std::string> table;
  for (const auto& e : kProtocolKeywords) {
    table.emplace_back(e.keyword);
    EXPECT_STREQ(ToString(e.protocol), e.keyword);
    EXPECT_EQ(ProtocolFromKeyword(e.keyword), e.protocol);
  }
  EXPECT_EQ(schema["properties"]["protocol"]["enum"].get<std::vector<std::string>>(), table);
  EXPECT_FALSE(ProtocolFromKeyword("const_fcl").has_value());
}

const char* kBase = "base:\n  system: {n: 200, lx: 16}\n  run: {strain: 3}\n";

void ExpectFamilyError(const std::string& path, int line, int column, const std::string& needle) {
  try {
    LoadFamilyFile(path);
    FAIL() << "no error for " << path;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line, line) << e.what();
    EXPECT_EQ(e.column, column) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Family, ConstPhiIsVolumeControlled) {
  ScratchDir dir;
  Family f = LoadFamilyFile(dir.Write("f.yaml", std::string("family: phi\nprotocol: const_phi\n") + kBase +
                                                    "values:\n  phi: [0.43, 0.54, 0.63, 0.76]\n  rate: [0.01, 0.1]\n"));
  ASSERT_EQ(f.runs.size(), 8u);
  EXPECT_EQ(f.runs[0].resolved.config.control.mode, ControlMode::kVolume);
  EXPECT_EQ(f.runs[0].resolved.config.control.phi, 0.43);
  EXPECT_EQ(f.runs[1].resolved.config.control.rate, 0.1);  // the last axis varies fastest
  EXPECT_EQ(f.runs[7].controls.phi_target, 0.76);
  EXPECT_EQ(f.runs[0].resolved.config.system.n, 200);
}

TEST(Family, BinarySetsModelAndFraction) {
  ScratchDir dir;
  Family f = LoadFamilyFile(dir.Write("f.yaml", std::string("family: bin\nprotocol: binary\n") + kBase +
                                                    "values:\n  frictional_fraction: [0, 0.5, 1]\n  J: 0.01\n"));
  ASSERT_EQ(f.runs.size(), 3u);
  EXPECT_EQ(f.runs[1].resolved.config.friction.model, FrictionModel::kBinary);
  EXPECT_EQ(f.runs[1].resolved.config.friction.frictional_fraction, 0.5);
  EXPECT_EQ(f.runs[1].controls.frictional_fraction, 0.5);
  EXPECT_EQ(f.runs[1].controls.J, 0.01);
}

TEST(Family, LogRangeIsTidyAndInclusive) {
  ScratchDir dir;
  Family f = LoadFamilyFile(dir.Write("f.yaml", std::string("family: clm\nprotocol: const_fcl_pd\n") + kBase +
                                                    "values:\n  fcl: 0.1\n  J: {from: 1.0e-4, to: 1.0e-1, points: 4, spacing: log}\n"));
  ASSERT_EQ(f.runs.size(), 4u);
  EXPECT_EQ(f.runs[0].resolved.config.control.J, 1e-4);
  EXPECT_EQ(f.runs[1].resolved.config.control.J, 1e-3);
  EXPECT_EQ(f.runs[2].resolved.config.control.J, 1e-2);
  EXPECT_EQ(f.runs[3].resolved.config.control.J, 1e-1);
  EXPECT_EQ(f.runs[2].resolved.config.friction.fcl, 0.1);
}

TEST(Family, ConstFclGdDerivesFclFromJ) {
  ScratchDir dir;
  Family f = LoadFamilyFile(dir.Write("f.yaml", std::string("family: gd\nprotocol: const_fcl_gd\n") + kBase +
                                                    "values:\n  fcl_gd: [300]\n  J: [0.01, 0.001]\n"));
  ASSERT_EQ(f.runs.size(), 2u);
  EXPECT_DOUBLE_EQ(f.runs[0].resolved.config.friction.fcl, 3.0);
  EXPECT_DOUBLE_EQ(f.runs[1].resolved.config.friction.fcl, 0.3);
  EXPECT_EQ(f.runs[1].controls.fcl_gd, 300);
  EXPECT_EQ(f.runs[0].resolved.config.friction.model, FrictionModel::kCriticalLoad);
}

TEST(Family, DFamilyFollowsThePowerLaw) {
  ScratchDir dir;
  Family f = LoadFamilyFile(dir.Write("f.yaml", std::string("family: d\nprotocol: d_family\n") + kBase +
                                                    "values:\n  D: 1\n  J0: 0.001\n  alpha: [-2, 0.5]\n  J: [0.01, 0.1]\n"));
  ASSERT_EQ(f.runs.size(), 4u);
  for (const PlannedRun& r : f.runs) {
    double expected = r.controls.D * std::pow(r.resolved.config.control.J / r.controls.J0, -r.controls.alpha);
    EXPECT_NEAR(r.resolved.config.friction.fcl, expected, 1e-10 * expected) << r.label;
  }
  EXPECT_DOUBLE_EQ(f.runs[0].resolved.config.friction.fcl, 100.0);  // alpha=-2, J/J0=10
}

TEST(Family, GridTakesAnyRunKeys) {
  ScratchDir dir;
  Family f = LoadFamilyFile(dir.Write("f.yaml", std::string("family: g\nprotocol: grid\n") + kBase +
                                                    "values:\n  friction.model: [frictionless, constant]\n  system.seed: [1, 2, 3]\n"));
  ASSERT_EQ(f.runs.size(), 6u);
  EXPECT_EQ(f.runs[5].resolved.config.friction.model, FrictionModel::kConstant);
  EXPECT_EQ(f.runs[5].resolved.config.system.seed, 3u);
}

TEST(Family, IdentityIsStableAndLocal) {
  ScratchDir dir;
  std::string head = std::string("family: clm\nprotocol: const_fcl_pd\n") + kBase;
  Family a = LoadFamilyFile(dir.Write("a.yaml", head + "values:\n  fcl: 0.1\n  J: [0.01, 0.02, 0.03]\n"));
  Family b = LoadFamilyFile(dir.Write("b.yaml", head + "values:\n  J: [0.01, 0.02, 0.04]\n  fcl: [0.1]\n"));
  EXPECT_EQ(a.runs[0].id, b.runs[0].id);
  EXPECT_EQ(a.runs[1].id, b.runs[1].id);
  EXPECT_NE(a.runs[2].id, b.runs[2].id);
  EXPECT_EQ(a.runs[0].id, RunId(a.runs[0].resolved.config));
  EXPECT_EQ(a.runs[0].id.size(), 16u);
}

TEST(Family, WarmStartChainsAlongJ) {
  ScratchDir dir;
  Family f = LoadFamilyFile(dir.Write("f.yaml", std::string("family: w\nprotocol: const_fcl_pd\nwarm_start: along J\n") +
                                                    kBase + "values:\n  fcl: [0.1, 1]\n  J: [0.01, 0.1, 0.03]\n"));
  ASSERT_EQ(f.runs.size(), 6u);
  std::map<std::string, const PlannedRun*> by_id;
  for (const PlannedRun& r : f.runs) by_id[r.id] = &r;
  int fresh = 0;
  for (const PlannedRun& r : f.runs) {
    if (r.warm_start_from_id.empty()) {
      ++fresh;
      EXPECT_EQ(r.resolved.config.control.J, 0.1);  // the largest J starts fresh
      continue;
    }
    const PlannedRun* source = by_id.at(r.warm_start_from_id);
    EXPECT_GT(source->resolved.config.control.J, r.resolved.config.control.J);
    EXPECT_EQ(source->resolved.config.friction.fcl, r.resolved.config.friction.fcl);
    EXPECT_NE(r.id, RunId(r.resolved.config));  // the id names its starting state
  }
  EXPECT_EQ(fresh, 2);
}

TEST(Family, ErrorsNameTheirPlace) {
  ScratchDir dir;
  ExpectFamilyError(dir.Write("a.yaml", "family: x\nprotocol: spiral\nvalues: {J: 1}\n"), 2, 11,
                    "a.yaml:2:11: protocol: 'spiral' must be one of");
  ExpectFamilyError(dir.Write("b.yaml", "family: x\nprotocol: binary\n"), 1, 1, "values: required key is missing");
  ExpectFamilyError(dir.Write("c.yaml", "family: x\nprotocol: binary\nvalues:\n  J: 0.01\n"), 3, 1,
                    "values.frictional_fraction: required by protocol binary");
  ExpectFamilyError(dir.Write("d.yaml", "family: x\nprotocol: const_fcl_pd\nvalues:\n  fcl: 1\n  J: {from: 0.1, to: 0.01, points: 3}\n"),
                    5, 13, "values.J.from: 0.1 must not exceed to (0.01)");
  ExpectFamilyError(dir.Write("e.yaml", "family: x\nprotocol: const_fcl_pd\nvalues:\n  fcl: 1\n  J: {from: 0.01, to: 0.1, points: 0}\n"),
                    5, 36, "values.J.points: 0 must be >= 1");
  ExpectFamilyError(dir.Write("f.yaml", "family: x\nprotocol: const_fcl_pd\nvalues:\n  fcl: 1\n  J: [0.01, 0.01]\n"),
                    3, 1, "expand to the same run");
  ExpectFamilyError(dir.Write("g.yaml", "family: ../up\nprotocol: grid\nvalues: {system.seed: 1}\n"), 1, 9,
                    "family: '../up' must match");
  ExpectFamilyError(dir.Write("h.yaml", "family: x\nprotocol: binary\nvalues:\n  frictional_fraction: [0.5]\n  JJ: 0.01\n"),
                    5, 3, "values.JJ: not a parameter of protocol binary (did you mean 'J'?)");
  ExpectFamilyError(dir.Write("i.yaml", "family: x\nprotocol: const_fcl_pd\nvalues:\n  fcl: 1\n  J: {from: 0.001, to: 0.1, points: 2000}\n"),
                    3, 1, "expands to 2000 runs, more than the limit of 1000");
  ExpectFamilyError(dir.Write("j.yaml", "family: x\nprotocol: const_fcl_pd\nvalues:\n  fcl: -1\n  J: 0.1\n"), 4, 8,
                    "friction.fcl: -1 must be >= 0");
  ExpectFamilyError(dir.Write("k.yaml", "family: x\nprotocol: binary\nbase:\n  friction:\n    model: clm\nvalues:\n  frictional_fraction: 0.5\n  J: 0.1\n"),
                    5, 12, "base.friction.model: 'clm' conflicts with protocol binary");
  ExpectFamilyError(dir.Write("l.yaml", "family: x\nprotocol: binary\nbase:\n  system:\n    nn: 3\nvalues:\n  frictional_fraction: 0.5\n  J: 0.1\n"),
                    5, 5, "base.system.nn: unknown key (did you mean 'n'?)");
}

TEST(Family, CommandLineMaxRunsWinsOverTheFamilyLimit) {
  ScratchDir dir;
  std::string path = dir.Write("f.yaml", "family: x\nprotocol: const_fcl_pd\nmax_runs: 2\nvalues:\n  fcl: 1\n  J: [0.01, 0.02, 0.03]\n");
  EXPECT_THROW(LoadFamilyFile(path), ConfigError);
  ExpansionLimits limits;
  limits.command_line_max_runs = 3;
  EXPECT_EQ(LoadFamilyFile(path, limits).runs.size(), 3u);
  // --max-runs is a limit, not a switch: below the expansion it still refuses.
  limits.command_line_max_runs = 2;
  try {
    LoadFamilyFile(path, limits);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the limit of 2 (raise --max-runs)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dst::sweep

namespace dst::sweep {
namespace {

// overrides: a region of the protocol's curve gets its own settings (here the
// integrator below J = 1e-4) inside one family; the other runs keep their ids,
// and a warm-start chain runs through the region unbroken.
TEST(FamilyOverrides, SetRunKeysOnTheSelectedRegionOnly) {
  testing::ScratchDir dir;
  const std::string values = "values:\n  frictional_fraction: [0, 1]\n  J: [1.0e-3, 1.0e-4, 1.0e-5]\n";
  const std::string head = std::string("family: bin\nprotocol: binary\nwarm_start: along J descending\n") + kBase;
  Family plain = LoadFamilyFile(dir.Write("plain.yaml", head + values));
  Family split = LoadFamilyFile(dir.Write(
      "split.yaml", head + values +
                        "overrides:\n  - when: {J: {max: 1.0e-4}}\n    set: {run.integrator: rkc, run.strain: 2}\n"
                        "  - when: {J: {max: 1.0e-5}, frictional_fraction: {min: 0.5}}\n    set: {run.rkc_stages: 32}\n"));
  ASSERT_EQ(split.runs.size(), 6u);
  for (std::size_t k = 0; k < split.runs.size(); ++k) {
    const RunConfig& c = split.runs[k].resolved.config;
    const bool low = c.control.J <= 1e-4;
    EXPECT_EQ(c.run.integrator, low ? Integrator::kRkc : Integrator::kEuler) << split.runs[k].label;
    EXPECT_EQ(c.run.strain, low ? 2.0 : 3.0) << split.runs[k].label;
    const bool both = c.control.J <= 1e-5 && c.friction.frictional_fraction >= 0.5;
    EXPECT_EQ(c.run.rkc_stages, both ? 32 : 16) << split.runs[k].label;
    if (!low) {
      EXPECT_EQ(split.runs[k].id, plain.runs[k].id) << split.runs[k].label;  // outside every region
    } else {
      EXPECT_NE(split.runs[k].id, plain.runs[k].id) << split.runs[k].label;
      EXPECT_FALSE(split.runs[k].warm_start_from_id.empty());  // the chain goes on through the region
    }
  }
}

TEST(FamilyOverrides, BadOverridesNameThePlace) {
  testing::ScratchDir dir;
  const std::string head = std::string("family: bin\nprotocol: binary\n") + kBase +
                           "values:\n  frictional_fraction: [0, 1]\n  J: [1.0e-3, 1.0e-4]\n";
  ExpectFamilyError(dir.Write("a.yaml", head + "overrides:\n  - when: {J: {max: 1.0e-4}}\n    set: {run.integratr: rkc}\n"),
                    11, 11, "overrides[0].set.run.integratr: not a run key (did you mean 'run.integrator'?)");
  ExpectFamilyError(dir.Write("b.yaml", head + "overrides:\n  - when: {fcl: {max: 1}}\n    set: {run.integrator: rkc}\n"),
                    10, 12, "overrides[0].when.fcl: not one of this family's values");
  ExpectFamilyError(dir.Write("c.yaml", head + "overrides:\n  - when: {J: {min: 1, max: 0.1}}\n    set: {run.strain: 2}\n"),
                    10, 15, "min must not exceed max");
  // The value itself is checked as every run key is, with the run's own rules.
  EXPECT_THROW(LoadFamilyFile(dir.Write("d.yaml", head + "overrides:\n  - when: {J: {max: 1.0e-4}}\n    set: {run.integrator: rk4}\n")),
               ConfigError);
}

}  // namespace
}  // namespace dst::sweep

namespace dst::sweep {
namespace {

// points: runs beyond the product of values (docs/workflows.md, "Extra points").
const std::string kPointsHead = std::string("family: bin\nprotocol: binary\n") + kBase +
                                "values:\n  J: [1.0e-3, 1.0e-4]\n  frictional_fraction: [0.6, 0.7]\n"
                                "  system.seed: [1, 2]\n";

// The product first, in its order and with its ids, then the points in file order,
// labelled as product runs are; a point's id is the one the product gives the same
// values, however the point spells its numbers.
TEST(FamilyPoints, ExpandAfterTheProductWithProductIds) {
  testing::ScratchDir dir;
  Family plain = LoadFamilyFile(dir.Write("plain.yaml", kPointsHead));
  Family f = LoadFamilyFile(dir.Write(
      "f.yaml", kPointsHead + "points:\n  - {J: 1.0e-4, frictional_fraction: 0.7, system.seed: 3}\n"
                              "  - {J: 1.0e-04, frictional_fraction: 0.70, system.seed: 4}\n"));
  ASSERT_EQ(plain.runs.size(), 8u);
  ASSERT_EQ(f.runs.size(), 10u);
  for (std::size_t k = 0; k < plain.runs.size(); ++k) {
    EXPECT_EQ(f.runs[k].id, plain.runs[k].id) << f.runs[k].label;
    EXPECT_EQ(f.runs[k].label, plain.runs[k].label);
    EXPECT_EQ(f.runs[k].origin_key, "values");
  }
  EXPECT_EQ(f.runs[8].label, "J=1.0e-4 frictional_fraction=0.7 system.seed=3");
  EXPECT_EQ(f.runs[9].label, "J=1.0e-04 frictional_fraction=0.70 system.seed=4");
  EXPECT_EQ(f.runs[8].origin_key, "points[0]");
  EXPECT_EQ(f.runs[9].origin_key, "points[1]");
  EXPECT_EQ(f.runs[8].origin.line, 11);
  EXPECT_EQ(f.runs[8].resolved.config.system.seed, 3u);
  EXPECT_EQ(f.runs[9].resolved.config.friction.frictional_fraction, 0.7);
  EXPECT_EQ(f.runs[9].controls.J, 1e-4);
  Family seeds = LoadFamilyFile(dir.Write(
      "seeds.yaml", std::string("family: other\nprotocol: binary\n") + kBase +
                        "values:\n  frictional_fraction: 0.7\n  system.seed: [3, 4]\n  J: 1.0e-4\n"));
  ASSERT_EQ(seeds.runs.size(), 2u);
  EXPECT_EQ(f.runs[8].id, seeds.runs[0].id);
  EXPECT_EQ(f.runs[9].id, seeds.runs[1].id);
}

TEST(FamilyPoints, KeysAreExactlyThoseOfValues) {
  testing::ScratchDir dir;
  // line 11 is the first point
  ExpectFamilyError(dir.Write("a.yaml", kPointsHead + "points:\n  - {J: 1.0e-4, frictional_fraction: 0.7}\n"), 11, 5,
                    "a.yaml:11:5: points[0].system.seed: missing: a point names exactly the keys of values (J, "
                    "frictional_fraction, system.seed)");
  ExpectFamilyError(dir.Write("b.yaml", kPointsHead + "points:\n  - {J: 1.0e-4, frictional_fraction: 0.7, system.seed: 3}\n"
                                                      "  - {J: 1.0e-4, frictional_fraction: 0.7, system.seed: 4, run.strain: 2}\n"),
                    12, 59, "b.yaml:12:59: points[1].run.strain: not one of this family's values: a point names exactly");
  ExpectFamilyError(dir.Write("c.yaml", kPointsHead + "points:\n  - {J: 1.0e-4, frictional_fractoin: 0.7, system.seed: 3}\n"),
                    11, 17, "points[0].frictional_fractoin: not one of this family's values: a point names exactly the "
                            "keys of values (J, frictional_fraction, system.seed) (did you mean 'frictional_fraction'?)");
  // A value is checked as the product's are, at the point's line.
  ExpectFamilyError(dir.Write("d.yaml", kPointsHead + "points:\n  - {J: 1.0e-4, frictional_fraction: 1.5, system.seed: 3}\n"),
                    11, 38, "d.yaml:11:38: friction.frictional_fraction: 1.5 must be <=");
  ExpectFamilyError(dir.Write("e.yaml", kPointsHead + "points:\n  - {J: [1.0e-4], frictional_fraction: 0.7, system.seed: 3}\n"),
                    11, 9, "points[0].J");
}

TEST(FamilyPoints, ARepeatedRunIsAnErrorNamingBoth) {
  testing::ScratchDir dir;
  ExpectFamilyError(dir.Write("a.yaml", kPointsHead + "points:\n  - {J: 1.0e-4, frictional_fraction: 0.7, system.seed: 3}\n"
                                                      "  - {J: 0.0001, frictional_fraction: 0.6, system.seed: 2}\n"),
                    12, 5, "a.yaml:12:5: points[1]: 'J=1.0e-4 frictional_fraction=0.6 system.seed=2' (values) and "
                           "'J=0.0001 frictional_fraction=0.6 system.seed=2' (points[1]) expand to the same run; "
                           "remove the point");
  ExpectFamilyError(dir.Write("b.yaml", kPointsHead + "points:\n  - {J: 1.0e-4, frictional_fraction: 0.7, system.seed: 3}\n"
                                                      "  - {J: 1.0e-4, frictional_fraction: 0.7, system.seed: 3}\n"),
                    12, 5, "'J=1.0e-4 frictional_fraction=0.7 system.seed=3' (points[0]) and "
                           "'J=1.0e-4 frictional_fraction=0.7 system.seed=3' (points[1]) expand to the same run; "
                           "remove the duplicate point");
  // In a warm-start chain the repeat would get another id (it would start from its
  // twin): compared by configuration, it is refused all the same.
  ExpectFamilyError(dir.Write("c.yaml", std::string("warm_start: along J\n") + kPointsHead +
                                            "points:\n  - {J: 1.0e-4, frictional_fraction: 0.7, system.seed: 1}\n"),
                    12, 5, "(values) and 'J=1.0e-4 frictional_fraction=0.7 system.seed=1' (points[0]) expand to the same run");
}

TEST(FamilyPoints, OverridesSelectPointsByValue) {
  testing::ScratchDir dir;
  Family f = LoadFamilyFile(dir.Write(
      "f.yaml", kPointsHead + "points:\n  - {J: 1.0e-5, frictional_fraction: 0.7, system.seed: 3}\n"
                              "  - {J: 1.0e-3, frictional_fraction: 0.7, system.seed: 3}\n"
                              "overrides:\n  - when: {J: {max: 1.0e-4}, system.seed: {min: 3}}\n"
                              "    set: {run.integrator: rkc}\n"));
  ASSERT_EQ(f.runs.size(), 10u);
  for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(f.runs[k].resolved.config.run.integrator, Integrator::kEuler);
  EXPECT_EQ(f.runs[8].resolved.config.run.integrator, Integrator::kRkc);  // J 1e-5, seed 3
  EXPECT_EQ(f.runs[9].resolved.config.run.integrator, Integrator::kEuler);  // J 1e-3: outside
}

// A point joins the chain of the runs with its values but J (numbers by value);
// alone in its chain it starts fresh.
TEST(FamilyPoints, JoinTheWarmStartChainOfTheirOtherValues) {
  testing::ScratchDir dir;
  Family f = LoadFamilyFile(dir.Write(
      "f.yaml", std::string("warm_start: along J descending\n") + kPointsHead +
                    "points:\n  - {J: 1.0e-5, frictional_fraction: 0.70, system.seed: 1}\n"
                    "  - {J: 1.0e-4, frictional_fraction: 0.7, system.seed: 3}\n"));
  ASSERT_EQ(f.runs.size(), 10u);
  std::map<std::string, const PlannedRun*> by_origin;
  const PlannedRun* chain_end = nullptr;  // J 1e-4, 0.7, seed 1
  for (const PlannedRun& r : f.runs) {
    by_origin[r.origin_key + r.label] = &r;
    if (r.label == "J=1.0e-4 frictional_fraction=0.7 system.seed=1") chain_end = &r;
  }
  ASSERT_NE(chain_end, nullptr);
  const PlannedRun& lower = *by_origin.at("points[0]J=1.0e-5 frictional_fraction=0.70 system.seed=1");
  const PlannedRun& alone = *by_origin.at("points[1]J=1.0e-4 frictional_fraction=0.7 system.seed=3");
  EXPECT_EQ(lower.warm_start_from_id, chain_end->id);
  EXPECT_EQ(alone.warm_start_from_id, "");
  EXPECT_EQ(alone.id, RunId(alone.resolved));
  // The chain's runs above the point keep their ids.
  Family plain = LoadFamilyFile(dir.Write("plain.yaml", std::string("warm_start: along J descending\n") + kPointsHead));
  std::set<std::string> plain_ids;
  for (const PlannedRun& r : plain.runs) plain_ids.insert(r.id);
  int kept = 0;
  for (const PlannedRun& r : f.runs) kept += plain_ids.count(r.id);
  EXPECT_EQ(kept, 8);
}

TEST(FamilyPoints, CountTowardTheExpansionLimit) {
  testing::ScratchDir dir;
  const std::string head = "family: x\nprotocol: const_fcl_pd\nmax_runs: 3\nvalues:\n  fcl: 1\n  J: [0.01, 0.02]\n";
  EXPECT_EQ(LoadFamilyFile(dir.Write("a.yaml", head + "points:\n  - {fcl: 1, J: 0.03}\n")).runs.size(), 3u);
  ExpectFamilyError(dir.Write("b.yaml", head + "points:\n  - {fcl: 1, J: 0.03}\n  - {fcl: 1, J: 0.04}\n"), 7, 1,
                    "b.yaml:7:1: points: 2 points beyond the 2 runs of values make 4 runs, more than the limit of 3 "
                    "(raise max_runs or pass --max-runs N)");
  ExpansionLimits limits;
  limits.command_line_max_runs = 4;
  EXPECT_EQ(LoadFamilyFile(dir.Write("c.yaml", head + "points:\n  - {fcl: 1, J: 0.03}\n  - {fcl: 1, J: 0.04}\n"), limits)
                .runs.size(),
            4u);
}

}  // namespace
}  // namespace dst::sweep
