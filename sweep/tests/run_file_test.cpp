#include "dst/sweep/run_file.hpp"

#include "dst/engine/contact_law.hpp"

#include <gtest/gtest.h>

#include "schema_validator.hpp"
#include "run_tree.hpp"
#include "test_support.hpp"

namespace dst::sweep {
namespace {

using testing::ScratchDir;

// Expects LoadRunFile to throw a ConfigError at line:col whose text contains needle.
void ExpectError(const std::string& path, int line, int column, const std::string& needle,
                 const std::vector<std::string>& overrides = {}) {
  try {
    LoadRunFile(path, overrides);
    FAIL() << "no error for " << path;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line, line) << e.what();
    EXPECT_EQ(e.column, column) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Sha256, MatchesFips180Examples) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(RunFile, EmptyMappingGivesDefaults) {
  ScratchDir dir;
  ResolvedRun r = LoadRunFile(dir.Write("run.yaml", "{}\n"));
  EXPECT_EQ(r.resolved_yaml, CanonicalYaml(RunConfig{}));
  EXPECT_EQ(r.config.system.n, 948);
  EXPECT_EQ(r.config.friction.model, FrictionModel::kCriticalLoad);
  EXPECT_EQ(r.config_hash(), Sha256Hex(r.resolved_yaml));
}

TEST(RunFile, CanonicalYamlRoundTrips) {
  RunConfig c;
  c.system.n = 300;
  c.control.J = 0.1 + 0.2;  // 0.30000000000000004 must survive
  c.friction.model = FrictionModel::kBinary;
  c.run.integrator = Integrator::kAdaptive;
  c.system.seed = 18446744073709551615ull;
  ResolvedRun r = ResolveRunNode(YAML::Load(CanonicalYaml(c)), "canonical.yaml");
  EXPECT_EQ(r.config.control.J, 0.1 + 0.2);
  EXPECT_EQ(r.config.system.seed, 18446744073709551615ull);
  EXPECT_EQ(r.resolved_yaml, CanonicalYaml(c));
}

TEST(RunFile, CanonicalYamlIsSortedAndStable) {
  std::string text = CanonicalYaml(RunConfig{});
  EXPECT_EQ(text.rfind("contact:\n  kn: 2000\n  kt_over_kn: 0.5\ncontrol:\n", 0), 0u) << text;
  EXPECT_NE(text.find("  J: 0.001\n"), std::string::npos);
  EXPECT_NE(text.find("  from: \"\"\n"), std::string::npos);
  EXPECT_EQ(text, CanonicalYaml(RunConfig{}));
}

TEST(RunFile, KeyOrderAndSpellingDoNotChangeTheHash) {
  ScratchDir dir;
  auto a = LoadRunFile(dir.Write("a.yaml", "control: {J: 1.0e-2, mode: pressure}\nsystem: {n: 300}\n"));
  auto b = LoadRunFile(dir.Write("b.yaml", "system:\n  n: 300\ncontrol:\n  J: 0.01\n"));
  EXPECT_EQ(a.config_hash(), b.config_hash());
  auto c = LoadRunFile(dir.Write("c.yaml", "system:\n  n: 301\ncontrol:\n  J: 0.01\n"));
  EXPECT_NE(a.config_hash(), c.config_hash());
}

TEST(RunFile, OverridesApplyAndAreValidated) {
  ScratchDir dir;
  std::string path = dir.Write("run.yaml", "system:\n  n: 300\n");
  auto r = LoadRunFile(path, {"control.J=0.05", "friction.model=binary", "system.n=400"});
  EXPECT_EQ(r.config.control.J, 0.05);
  EXPECT_EQ(r.config.friction.model, FrictionModel::kBinary);
  EXPECT_EQ(r.config.system.n, 400);
  ExpectError(path, 1, 1, "--set:1:1: friction.fcll: unknown key (did you mean 'friction.fcl'?)",
              {"friction.fcll=1"});
  ExpectError(path, 2, 11, "--set:2:11: control.J: -1 must be > 0", {"system.n=5", "control.J=-1"});
  ExpectError(path, 1, 1, "expected section.key=value", {"nonsense"});
}

TEST(RunFile, UnknownKeySuggestsTheClosest) {
  ScratchDir dir;
  std::string path = dir.Write("run.yaml", "system:\n  n: 300\nfriction:\n    fcll: 0.3\n");
  ExpectError(path, 4, 5, "run.yaml:4:5: friction.fcll: unknown key (did you mean 'fcl'?)");
  ExpectError(dir.Write("top.yaml", "frction:\n  fcl: 1\n"), 1, 1, "frction: unknown key (did you mean 'friction'?)");
}

TEST(RunFile, WrongTypesNameWhatWasFound) {
  ScratchDir dir;
  ExpectError(dir.Write("a.yaml", "system:\n  n: abc\n"), 2, 6, "system.n: expected integer, got 'abc'");
  ExpectError(dir.Write("b.yaml", "system:\n  n: 3.5\n"), 2, 6, "system.n: expected integer, got '3.5'");
  ExpectError(dir.Write("c.yaml", "control:\n  J: \"0.1\"\n"), 2, 6, "control.J: expected number, got '0.1'");
  ExpectError(dir.Write("d.yaml", "control: 3\n"), 1, 10, "control: expected a mapping, got '3'");
  ExpectError(dir.Write("e.yaml", "control:\n  J:\n"), 2, 3, "control.J: expected number, got null");
  ExpectError(dir.Write("f.yaml", "friction:\n  model: clmm\n"), 2, 10, "'clmm' must be one of frictionless, constant, clm, binary, clm_shifted (did you mean 'clm'?)");
}

TEST(RunFile, NonFiniteNumbersAreRejected) {
  ScratchDir dir;
  ExpectError(dir.Write("a.yaml", "system:\n  lx: .nan\n"), 2, 7, "system.lx: .nan must be finite");
  ExpectError(dir.Write("b.yaml", "control:\n  J: .inf\n"), 2, 6, "must be finite");
  ExpectError(dir.Write("c.yaml", "control:\n  J: -.Inf\n"), 2, 6, "must be finite");
  ExpectError(dir.Write("d.yaml", "control:\n  J: 1e999\n"), 2, 6, "must be finite");
}

TEST(RunFile, RangesFollowTheSchema) {
  ScratchDir dir;
  ExpectError(dir.Write("a.yaml", "control:\n  J: -1\n"), 2, 6, "a.yaml:2:6: control.J: -1 must be > 0");
  ExpectError(dir.Write("b.yaml", "control:\n  phi: 0.95\n"), 2, 8, "control.phi: 0.95 must be < 0.95");
  ExpectError(dir.Write("c.yaml", "system:\n  n: 1\n"), 2, 6, "system.n: 1 must be >= 2");
  ExpectError(dir.Write("d.yaml", "run:\n  dt_factor: 1.5\n"), 2, 14, "run.dt_factor: 1.5 must be <= 1");
}

TEST(RunFile, CrossKeyRulesComeFromIsValid) {
  ScratchDir dir;
  ExpectError(dir.Write("a.yaml", "run:\n  strain: 2\n  transient: 3\n"), 3, 14,
              "run.transient: 3: must be smaller than run.strain");
  // sample_every left at its default (0.01) is fine; set beyond strain it is not.
  ExpectError(dir.Write("b.yaml", "run:\n  strain: 1\n  sample_every: 2\n"), 3, 17, "run.sample_every");
}

TEST(RunFile, SyntaxErrorsCarryTheParserPosition) {
  ScratchDir dir;
  ExpectError(dir.Write("a.yaml", "system: [1, 2\ncontrol: 3\n"), 2, 8, "a.yaml:2:8: yaml: end of sequence flow not found");
}

TEST(RunFile, DuplicateKeysAreRejected) {
  ScratchDir dir;
  ExpectError(dir.Write("a.yaml", "system:\n  n: 3\n  n: 4\n"), 3, 3, "system.n: duplicate key");
}

TEST(RunFile, InitialFromResolvesAgainstTheRunFileFolder) {
  ScratchDir dir;
  dir.Write("sub/seed.h5", "x");
  auto r = LoadRunFile(dir.Write("sub/run.yaml", "initial:\n  from: seed.h5\n"));
  EXPECT_EQ(r.config.initial.from, std::filesystem::weakly_canonical(dir.path() / "sub/seed.h5").string());
  ExpectError(dir.Write("sub/missing.yaml", "initial:\n  from: nothere.h5\n"), 2, 9, "initial.from: 'nothere.h5' does not exist");
}

TEST(RunFile, MissingFileIsAnError) {
  try {
    LoadRunFile("/nonexistent/run.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/run.yaml: cannot open file");
  }
}

// The schema's defaults must be RunConfig's, key by key, and name every field.
TEST(RunSchema, DefaultsMatchRunConfigAndCoverEveryField) {
  YAML::Node canonical = YAML::Load(CanonicalYaml(RunConfig{}));
  for (const std::string& key_path : RunKeyPaths()) {
    const nlohmann::json* schema = SchemaForKeyPath("run.schema.json", key_path);
    ASSERT_NE(schema, nullptr) << key_path;
    ASSERT_TRUE(schema->contains("default")) << key_path;
    std::string section = key_path.substr(0, key_path.find('.'));
    std::string key = key_path.substr(key_path.find('.') + 1);
    std::string expected = canonical[section][key].Scalar();
    const nlohmann::json& d = (*schema)["default"];
    if (d.is_string()) {
      EXPECT_EQ(d.get<std::string>(), expected) << key_path;
    } else if (d.is_boolean()) {
      EXPECT_EQ(d.get<bool>() ? "true" : "false", expected) << key_path;
    } else {
      EXPECT_DOUBLE_EQ(d.get<double>(), std::stod(expected)) << key_path;
    }
  }
  const nlohmann::json& root = EmbeddedSchemaJson("run.schema.json");
  std::size_t count = 0;
  for (auto& [section, s] : root["properties"].items()) count += s["properties"].size();
  EXPECT_EQ(count, RunKeyPaths().size());
}

// The schema's enums are the engine's tables: friction.model is kFrictionRules,
// row by row (adding a rule without its schema keyword, or the reverse, fails
// here); control.mode and run.integrator are kControlModes and kIntegrators.
TEST(RunSchema, EnumsAreTheEngineTables) {
  const auto schema_enum = [](const std::string& key_path) {
    const nlohmann::json* schema = SchemaForKeyPath("run.schema.json", key_path);
    EXPECT_NE(schema, nullptr) << key_path;
    return schema ? (*schema)["enum"].get<std::vector<std::string>>() : std::vector<std::string>{};
  };
  std::vector<std::string> rules;
  for (const auto& e : contact::kFrictionRules) rules.emplace_back(e.keyword);
  EXPECT_EQ(schema_enum("friction.model"), rules);
  std::vector<std::string> modes;
  for (ControlMode m : kControlModes) modes.emplace_back(ToString(m));
  EXPECT_EQ(schema_enum("control.mode"), modes);
  std::vector<std::string> integrators;
  for (Integrator i : kIntegrators) integrators.emplace_back(ToString(i));
  EXPECT_EQ(schema_enum("run.integrator"), integrators);
}

// The schema promises nothing IsValid refuses: every keyword of every enum key of
// the run schema, set alone on the defaults, loads into a config IsValid accepts
// ("heun" was in run.integrator's enum while IsValid rejected it).
TEST(RunSchema, EveryEnumKeywordLoadsIntoAValidConfig) {
  const nlohmann::json& root = EmbeddedSchemaJson("run.schema.json");
  std::size_t keywords = 0;
  for (auto& [section, s] : root["properties"].items()) {
    for (auto& [key, schema] : s["properties"].items()) {
      if (!schema.contains("enum")) continue;
      const std::string key_path = section + "." + key;
      for (const std::string& keyword : schema["enum"].get<std::vector<std::string>>()) {
        ++keywords;
        YAML::Node tree(YAML::NodeType::Map);
        SetRunKey(tree, key_path, YAML::Node(keyword));
        try {
          ResolvedRun run = ResolveRunNode(tree, "run.yaml");
          std::string why;
          EXPECT_TRUE(run.config.IsValid(&why)) << key_path << ": " << keyword << ": " << why;
        } catch (const ConfigError& e) {
          ADD_FAILURE() << key_path << ": " << keyword << ": " << e.what();
        }
      }
    }
  }
  // friction.model, control.mode and run.integrator each offer at least two.
  EXPECT_GE(keywords, 6u);
}

// Every keyword of the tables loads as its value; one the engine does not know is
// a ConfigError naming the key and the known values, never the default.
TEST(RunFile, UnknownEnumKeywordIsAConfigErrorNotTheDefault) {
  for (const auto& e : contact::kFrictionRules)
    EXPECT_EQ(ParseEnumKeyword<FrictionModel>(e.keyword, {"run.yaml", 3, 10}, "friction.model"), e.model);
  EXPECT_EQ(ParseEnumKeyword<ControlMode>("volume", {"run.yaml", 1, 1}, "control.mode"), ControlMode::kVolume);
  EXPECT_EQ(ParseEnumKeyword<Integrator>("rkc", {"run.yaml", 1, 1}, "run.integrator"), Integrator::kRkc);
  try {
    ParseEnumKeyword<FrictionModel>("coulomb", {"run.yaml", 3, 10}, "friction.model");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "run.yaml:3:10: friction.model: 'coulomb' is not one of the engine's values "
              "(frictionless, constant, clm, binary, clm_shifted)");
  }
  EXPECT_THROW(ParseEnumKeyword<ControlMode>("shear", {"run.yaml", 1, 1}, "control.mode"), ConfigError);
  EXPECT_THROW(ParseEnumKeyword<Integrator>("verlet", {"run.yaml", 1, 1}, "run.integrator"), ConfigError);
  // Through the loader: each keyword of the table reaches the config.
  for (const auto& e : contact::kFrictionRules) {
    const ResolvedRun r = ResolveRunNode(YAML::Load(std::string("friction: {model: ") + e.keyword + "}"), "x.yaml");
    EXPECT_EQ(r.config.friction.model, e.model) << e.keyword;
  }
}

}  // namespace
}  // namespace dst::sweep
