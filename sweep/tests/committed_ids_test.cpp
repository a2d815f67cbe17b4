// Run ids never change (docs/workflows.md): the committed records under
// results/runs/ are found by id, so planning must re-derive, byte for byte, the id
// and the resolved YAML each record holds. Any change to family expansion, the
// scalar rules, the schema walk or the canonical form that moved one of them fails
// here.
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "dst/sweep/family.hpp"
#include "dst/sweep/run_file.hpp"
#include "dst/sweep/sha256.hpp"
#include "identity.hpp"

namespace dst::sweep {
namespace {

namespace fs = std::filesystem;

struct CommittedRecord {
  std::string path;
  nlohmann::json json;
};

std::vector<CommittedRecord> CommittedRecords() {
  std::vector<CommittedRecord> records;
  const fs::path runs = fs::path(DST_SOURCE_DIR) / "results" / "runs";
  if (!fs::is_directory(runs)) return records;
  for (const auto& entry : fs::directory_iterator(runs)) {
    const fs::path record = entry.path() / "record.json";
    if (!fs::is_regular_file(record)) continue;
    std::ifstream in(record);
    records.push_back({record.string(), nlohmann::json::parse(in)});
  }
  return records;
}

// The identity formula itself, for records of every physics version: the id is
// the hash of the stored resolved YAML, the physics version and the warm start.
TEST(CommittedRecords, IdIsTheHashOfTheStoredIdentityText) {
  const std::vector<CommittedRecord> records = CommittedRecords();
  if (records.empty()) GTEST_SKIP() << "no committed records under results/runs";
  for (const CommittedRecord& r : records) {
    std::string text = r.json["resolved_yaml"].get<std::string>() + "physics_version=" +
                       std::to_string(r.json["physics_version"].get<int>());
    const std::string warm = r.json.value("warm_start_from", "");
    if (!warm.empty()) text += "\nwarm_start_from=" + warm;
    EXPECT_EQ(Sha256Hex(text).substr(0, kRunIdHexDigits), r.json["id"].get<std::string>()) << r.path;
  }
}

// Every record of this physics version is planned, under its id and with its
// resolved YAML and warm start, by each family it names (workflows/<family>.yaml),
// and its resolved YAML loaded as a run file gives the same canonical text and id.
TEST(CommittedRecords, PlanningReDerivesTheirIdsAndResolvedYaml) {
  std::map<std::string, std::vector<const CommittedRecord*>> by_family;
  const std::vector<CommittedRecord> records = CommittedRecords();
  for (const CommittedRecord& r : records) {
    if (r.json["physics_version"].get<int>() != kPhysicsVersion) continue;
    for (const auto& family : r.json["families"]) by_family[family.get<std::string>()].push_back(&r);
  }
  if (by_family.empty()) GTEST_SKIP() << "no committed records of physics version " << kPhysicsVersion;
  for (const auto& [name, members] : by_family) {
    const fs::path file = fs::path(DST_SOURCE_DIR) / "workflows" / (name + ".yaml");
    ASSERT_TRUE(fs::is_regular_file(file)) << name << " has committed records but no " << file;
    const Family family = LoadFamilyFile(file.string());
    std::map<std::string, const PlannedRun*> planned;
    for (const PlannedRun& run : family.runs) planned[run.id] = &run;
    for (const CommittedRecord* r : members) {
      const std::string id = r->json["id"].get<std::string>();
      const std::string resolved_yaml = r->json["resolved_yaml"].get<std::string>();
      const std::string warm = r->json.value("warm_start_from", "");
      auto it = planned.find(id);
      ASSERT_NE(it, planned.end()) << name << " no longer plans " << r->path;
      EXPECT_EQ(it->second->resolved.resolved_yaml, resolved_yaml) << r->path;
      EXPECT_EQ(it->second->warm_start_from_id, warm) << r->path;

      const ResolvedRun reloaded = ResolveRunNode(YAML::Load(resolved_yaml), r->path);
      EXPECT_EQ(reloaded.resolved_yaml, resolved_yaml) << r->path;
      EXPECT_EQ(RunId(reloaded.config, warm), id) << r->path;
    }
  }
}

}  // namespace
}  // namespace dst::sweep
