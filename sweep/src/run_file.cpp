#include "dst/sweep/run_file.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/anchor.h>
#include <yaml-cpp/eventhandler.h>
#include <fmt/ranges.h>

#include "dst/engine/contact_law.hpp"
#include "dst/engine/memory_estimate.hpp"

#include "run_tree.hpp"
#include "schema_validator.hpp"
#include "yaml_scalar.hpp"

namespace dst::sweep {

namespace {

constexpr const char* kRunSchema = "run.schema.json";

// One place lists every RunConfig field with its dotted key, so loading and the
// canonical form can never disagree about names. Keep in step with config.hpp
// and schemas/run.schema.json (a unit test checks both directions).
template <class Config, class Visitor>
void ForEachField(Config& c, Visitor&& visit) {
  visit("system.n", c.system.n);
  visit("system.lx", c.system.lx);
  visit("system.polydispersity", c.system.polydispersity);
  visit("system.seed", c.system.seed);
  visit("system.excluded_layers", c.system.excluded_layers);
  visit("contact.kn", c.contact.kn);
  visit("contact.kt_over_kn", c.contact.kt_over_kn);
  visit("friction.model", c.friction.model);
  visit("friction.mu", c.friction.mu);
  visit("friction.fcl", c.friction.fcl);
  visit("friction.frictional_fraction", c.friction.frictional_fraction);
  visit("control.mode", c.control.mode);
  visit("control.J", c.control.J);
  visit("control.phi", c.control.phi);
  visit("control.rate", c.control.rate);
  visit("run.strain", c.run.strain);
  visit("run.transient", c.run.transient);
  visit("run.settle_strain", c.run.settle_strain);
  visit("run.settle_time", c.run.settle_time);
  visit("run.undrained_settle_time", c.run.undrained_settle_time);
  visit("run.dt_factor", c.run.dt_factor);
  visit("run.integrator", c.run.integrator);
  visit("run.max_displacement", c.run.max_displacement);
  visit("run.rkc_stages", c.run.rkc_stages);
  visit("run.rkc_damping", c.run.rkc_damping);
  visit("run.sample_every", c.run.sample_every);
  visit("run.checkpoint_every", c.run.checkpoint_every);
  visit("run.target_rel_error", c.run.target_rel_error);
  visit("run.target_phi_error", c.run.target_phi_error);
  visit("run.min_measure_time", c.run.min_measure_time);
  visit("run.max_time", c.run.max_time);
  visit("run.max_overlap", c.run.max_overlap);
  visit("run.threads", c.run.threads);
  visit("output.snapshot_every", c.output.snapshot_every);
  visit("output.velocity_bins", c.output.velocity_bins);
  visit("initial.from", c.initial.from);
}

std::pair<std::string, std::string> SplitKeyPath(const std::string& key_path) {
  std::size_t dot = key_path.find('.');
  return {key_path.substr(0, dot), dot == std::string::npos ? "" : key_path.substr(dot + 1)};
}

YAML::Node FindKey(const YAML::Node& root, const std::string& key_path) {
  auto [section, key] = SplitKeyPath(key_path);
  if (!root.IsMap()) return YAML::Node();
  const YAML::Node s = root[section];
  if (!s.IsDefined() || !s.IsMap() || key.empty()) return s;
  return s[key];
}

SourceLocation LocationOfKey(const RunTreeSource& source, const YAML::Node& root, const std::string& key_path);

template <class Enum, std::size_t N>
std::optional<Enum> FindByToString(const std::string& keyword, const Enum (&values)[N]) {
  for (Enum v : values)
    if (keyword == ToString(v)) return v;
  return std::nullopt;
}

// The enum value a run-file keyword names, if the engine knows it.
template <class Enum>
std::optional<Enum> EnumFromKeyword(const std::string& keyword);
template <>
std::optional<FrictionModel> EnumFromKeyword<FrictionModel>(const std::string& keyword) {
  return contact::FrictionModelFromKeyword(keyword);
}
template <>
std::optional<ControlMode> EnumFromKeyword<ControlMode>(const std::string& keyword) {
  return FindByToString(keyword, kControlModes);
}
template <>
std::optional<Integrator> EnumFromKeyword<Integrator>(const std::string& keyword) {
  return FindByToString(keyword, kIntegrators);
}

// The tree's leaves by dotted key, found in one pass: looking each RunConfig field
// up with operator[] walked the section maps again per field, and yaml-cpp 0.7
// builds a std::stringstream for every key it does not find (key_to_string).
class LeafIndex {
 public:
  explicit LeafIndex(const YAML::Node& root) {
    if (!root.IsMap()) return;
    for (auto s = root.begin(); s != root.end(); ++s) {
      if (!s->second.IsMap()) continue;
      const std::string& section = s->first.Scalar();
      for (auto k = s->second.begin(); k != s->second.end(); ++k) {
        leaves_.emplace(section + "." + k->first.Scalar(), k->second);
      }
    }
  }
  // The node at "section.key", or an undefined node.
  YAML::Node Find(const char* key_path) const {
    auto it = leaves_.find(key_path);
    return it == leaves_.end() ? YAML::Node(YAML::NodeType::Undefined) : it->second;
  }

 private:
  std::map<std::string, YAML::Node, std::less<>> leaves_;
};

// Copies the tree's values into the config; the schema has already vetted them,
// but an enum keyword the engine does not know is still a ConfigError, never the
// default (the schema's enum and the engine's tables could disagree).
struct FieldReader {
  const YAML::Node& root;
  const RunTreeSource& source;
  const LeafIndex& leaves;
  template <class Enum>
  void ReadEnum(const char* key_path, const YAML::Node& node, Enum& field) const {
    if (auto known = EnumFromKeyword<Enum>(node.Scalar())) {
      field = *known;
      return;
    }
    // Located only for the error: LocationOfKey walks the tree again.
    field = ParseEnumKeyword<Enum>(node.Scalar(), LocationOfKey(source, root, key_path), key_path);
  }
  template <class T>
  void operator()(const char* key_path, T& field) const {
    const YAML::Node node = leaves.Find(key_path);
    if (!node.IsDefined() || node.IsNull()) return;
    if constexpr (std::is_same_v<T, int>) {
      field = static_cast<int>(*ReadInt64(node));
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
      field = *ReadUInt64(node);
    } else if constexpr (std::is_same_v<T, double>) {
      field = ReadScalar(node).number;
    } else if constexpr (std::is_same_v<T, std::string>) {
      field = node.Scalar();
    } else if constexpr (std::is_same_v<T, bool>) {
      field = ReadScalar(node).boolean;  // the schema admitted only true or false
    } else {
      static_assert(std::is_enum_v<T>);
      ReadEnum(key_path, node, field);
    }
  }
};

// The shortest text that reads back as the same double: one value, one spelling,
// so equal configs always hash equally (non-finite values never get here).
std::string ShortestDouble(double v) {
  char buffer[64];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, end);
}

std::string QuoteYamlString(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20) {
      out += fmt::format("\\x{:02x}", c);
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

struct FieldWriter {
  std::vector<std::pair<std::string, std::string>>* out;
  template <class T>
  void operator()(const char* key_path, const T& field) const {
    std::string text;
    if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::uint64_t>) {
      text = std::to_string(field);
    } else if constexpr (std::is_same_v<T, double>) {
      text = ShortestDouble(field);
    } else if constexpr (std::is_same_v<T, std::string>) {
      text = QuoteYamlString(field);
    } else if constexpr (std::is_same_v<T, bool>) {
      text = field ? "true" : "false";
    } else {
      text = ToString(field);
    }
    out->emplace_back(key_path, text);
  }
};

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError({path, 0, 0}, "", "cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

SourceLocation LocationOfKey(const RunTreeSource& source, const YAML::Node& root, const std::string& key_path) {
  YAML::Node node = FindKey(root, key_path);
  if (node.IsDefined()) return LocateKey(source, key_path, node.Mark());
  // A key left at its default: point at its section if present, else the file.
  std::string section = SplitKeyPath(key_path).first;
  YAML::Node s = root.IsMap() ? root[section] : YAML::Node();
  if (s.IsDefined()) return LocateKey(source, section, s.Mark());
  return LocateKey(source, key_path, YAML::Mark::null_mark());
}

void CheckInitialFrom(RunConfig& config, const RunTreeSource& source, const YAML::Node& root) {
  if (config.initial.from.empty()) return;
  namespace fs = std::filesystem;
  fs::path from(config.initial.from);
  if (from.is_relative()) from = fs::path(source.base_dir.empty() ? "." : source.base_dir) / from;
  // Every filesystem call takes an error_code: a path the OS refuses (too long, a
  // bad component) is a configuration error, not an exception (found by fuzzing,
  // tests/fuzz/regressions/initial_from_name_too_long.yaml).
  std::error_code ec;
  fs::path absolute = fs::weakly_canonical(fs::absolute(from, ec), ec);
  if (ec) absolute = fs::absolute(from, ec).lexically_normal();
  std::error_code stat_error;
  const bool regular = fs::is_regular_file(absolute, stat_error);
  if (!regular) {
    const bool missing = !stat_error || stat_error == std::errc::no_such_file_or_directory;
    throw ConfigError(LocationOfKey(source, root, "initial.from"), "initial.from",
                      missing ? fmt::format("'{}' does not exist (looked for {})", config.initial.from,
                                            absolute.string())
                              : fmt::format("{}: '{}' (looked for {})", stat_error.message(),
                                            config.initial.from, absolute.string()));
  }
  config.initial.from = absolute.string();
}

[[noreturn]] void ThrowUnknownKeyword(const std::string& keyword, const SourceLocation& where,
                                      const std::string& key_path, const std::vector<std::string>& known) {
  throw ConfigError(where, key_path,
                    fmt::format("'{}' is not one of the engine's values ({})", keyword, fmt::join(known, ", ")));
}

}  // namespace

template <>
FrictionModel ParseEnumKeyword<FrictionModel>(const std::string& keyword, const SourceLocation& where,
                                              const std::string& key_path) {
  if (auto m = EnumFromKeyword<FrictionModel>(keyword)) return *m;
  std::vector<std::string> known;
  for (const auto& e : contact::kFrictionRules) known.emplace_back(e.keyword);
  ThrowUnknownKeyword(keyword, where, key_path, known);
}

template <>
ControlMode ParseEnumKeyword<ControlMode>(const std::string& keyword, const SourceLocation& where,
                                          const std::string& key_path) {
  if (auto m = EnumFromKeyword<ControlMode>(keyword)) return *m;
  std::vector<std::string> known;
  for (ControlMode m : kControlModes) known.emplace_back(ToString(m));
  ThrowUnknownKeyword(keyword, where, key_path, known);
}

template <>
Integrator ParseEnumKeyword<Integrator>(const std::string& keyword, const SourceLocation& where,
                                        const std::string& key_path) {
  if (auto m = EnumFromKeyword<Integrator>(keyword)) return *m;
  std::vector<std::string> known;
  for (Integrator m : kIntegrators) known.emplace_back(ToString(m));
  ThrowUnknownKeyword(keyword, where, key_path, known);
}

const std::vector<std::string>& RunKeyPaths() {
  static const std::vector<std::string> paths = [] {
    std::vector<std::string> p;
    RunConfig c;
    ForEachField(c, [&](const char* key, auto&) { p.emplace_back(key); });
    std::sort(p.begin(), p.end());
    return p;
  }();
  return paths;
}

std::optional<RunKeyValue> RunKeyValueOf(const RunConfig& config, std::string_view key_path) {
  std::optional<RunKeyValue> value;
  ForEachField(config, [&](const char* key, const auto& field) {
    using T = std::decay_t<decltype(field)>;
    if (value || key_path != key) return;
    if constexpr (std::is_same_v<T, int>) {
      value = std::int64_t{field};
    } else if constexpr (std::is_same_v<T, std::uint64_t> || std::is_same_v<T, double> ||
                         std::is_same_v<T, std::string>) {
      value = field;
    } else if constexpr (std::is_same_v<T, bool>) {
      value = std::string(field ? "true" : "false");
    } else {
      value = std::string(ToString(field));
    }
  });
  return value;
}

void CheckRunKeyword(std::string_view key_path, const std::string& keyword, const SourceLocation& where) {
  RunConfig config;
  ForEachField(config, [&](const char* key, auto& field) {
    using T = std::decay_t<decltype(field)>;
    if constexpr (std::is_enum_v<T>) {
      if (key_path == key) ParseEnumKeyword<T>(keyword, where, key);
    }
  });
}

SourceLocation LocateKey(const RunTreeSource& source, const std::string& key_path, const YAML::Mark& mark) {
  // The longest recorded prefix wins: "values.J" covers "values.J[3]".
  std::string probe = key_path;
  while (!probe.empty()) {
    auto it = source.key_origins.find(probe);
    if (it != source.key_origins.end()) return it->second;
    std::size_t cut = probe.find_last_of(".[");
    if (cut == std::string::npos) break;
    probe.resize(cut);
  }
  if (mark.is_null()) return {source.origin_file, 0, 0};
  return {source.origin_file, mark.line + 1, mark.column + 1};
}

void SetRunKey(YAML::Node& root, const std::string& key_path, const YAML::Node& value) {
  auto [section, key] = SplitKeyPath(key_path);
  if (!root[section].IsDefined() || root[section].IsNull()) root[section] = YAML::Node(YAML::NodeType::Map);
  if (!root[section].IsMap()) return;  // the schema reports the malformed section
  root[section][key] = value;
}

namespace {

// Records where each document of a YAML stream starts and nothing else: the
// event-level parser lets ParseYamlText stop where YAML::LoadAll would not.
class DocumentStarts final : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// The start of every document in `text`. yaml-cpp 0.7's LoadAll never returns on
// some malformed streams, e.g. a stray ',' at the top level (jbeder/yaml-cpp#1040;
// fixed upstream by #1319, after 0.7): the parser reports an empty document without
// consuming the token, again and again, allocating each time. A document that starts
// where the previous one started is that loop, and is reported as a syntax error.
std::vector<YAML::Mark> DocumentStartsOf(const std::string& text, const std::string& origin_file) {
  std::istringstream stream(text);
  YAML::Parser parser(stream);
  DocumentStarts handler;
  while (parser.HandleNextDocument(handler)) {
    const std::size_t n = handler.starts.size();
    if (n >= 2 && handler.starts[n - 1].pos == handler.starts[n - 2].pos) {
      const YAML::Mark& m = handler.starts[n - 1];
      throw ConfigError({origin_file, m.line + 1, m.column + 1}, "yaml",
                        "the YAML parser cannot read past this point (a stray ',', ']' or '}' outside a "
                        "flow collection?)");
    }
  }
  return handler.starts;
}

// The machine's memory, read once: planning checks every run against it, and a
// sysconf per run showed in the profile.
double MachineMemoryBytes() {
  static const double bytes = PhysicalMemoryBytes();
  return bytes;
}

}  // namespace

YAML::Node ParseYamlText(const std::string& text, const std::string& origin_file) {
  std::vector<YAML::Mark> starts;
  YAML::Node first;
  try {
    starts = DocumentStartsOf(text, origin_file);
    // One document (or none): YAML::Load builds the first one and stops there.
    if (starts.size() <= 1) first = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError({origin_file, e.mark.line + 1, e.mark.column + 1}, "yaml", e.msg);
  }
  if (starts.empty()) return YAML::Node();
  if (starts.size() > 1) {
    // Reading only the first document would silently drop the rest of the file.
    const YAML::Mark m = starts[1];
    SourceLocation where{origin_file, 1, 1};
    if (!m.is_null()) {
      where = {origin_file, m.line + 1, m.column + 1};
    } else {
      // An empty document has no mark: point at the last '---' line.
      int line = 0;
      for (std::size_t begin = 0; begin < text.size(); ++line) {
        const std::size_t end = std::min(text.find('\n', begin), text.size());
        if (text.compare(begin, 3, "---") == 0) where = {origin_file, line + 1, 1};
        begin = end + 1;
      }
    }
    throw ConfigError(where, "yaml",
                      fmt::format("the file holds {} YAML documents (separated by '---'); dst reads exactly one: "
                                  "merge them or split the file",
                                  starts.size()));
  }
  return first;
}

YAML::Node ParseYamlFile(const std::string& path) { return ParseYamlText(ReadWholeFile(path), path); }

ResolvedRun ResolveRunTree(const YAML::Node& root, const RunTreeSource& source) {
  if (!root.IsDefined() || root.IsNull()) {
    throw ConfigError({source.origin_file, 1, 1}, "", "empty run file (write {} for a run with every default)");
  }
  if (auto finding = ValidateAgainstSchema(root, kRunSchema)) {
    std::string key = finding->key_path.empty() ? "(top level)" : finding->key_path;
    throw ConfigError(LocateKey(source, finding->key_path, finding->mark), key, finding->message);
  }
  ResolvedRun resolved;
  ForEachField(resolved.config, FieldReader{root, source, LeafIndex(root)});
  CheckInitialFrom(resolved.config, source, root);
  std::string why;
  // Both say "key: value: constraint". The memory bound is this machine's: a run
  // that cannot fit is refused here, before anything is computed, not by bad_alloc.
  if (!resolved.config.IsValid(&why) || !FitsInMemory(resolved.config, MachineMemoryBytes(), &why)) {
    std::size_t colon = why.find(": ");
    std::string key = colon == std::string::npos ? "" : why.substr(0, colon);
    std::string message = colon == std::string::npos ? why : why.substr(colon + 2);
    throw ConfigError(LocationOfKey(source, root, key), key, message);
  }
  resolved.resolved_yaml = CanonicalYaml(resolved.config);
  return resolved;
}

ResolvedRun ResolveRunNode(const YAML::Node& node, const std::string& origin_file) {
  RunTreeSource source;
  source.origin_file = origin_file;
  source.base_dir = std::filesystem::path(origin_file).parent_path().string();
  return ResolveRunTree(node, source);
}

ResolvedRun LoadRunFile(const std::string& path, const std::vector<std::string>& set_overrides) {
  YAML::Node root = ParseYamlFile(path);
  if (root.IsNull() && !set_overrides.empty()) root = YAML::Node(YAML::NodeType::Map);
  RunTreeSource source;
  source.origin_file = path;
  source.base_dir = std::filesystem::path(path).parent_path().string();
  for (std::size_t i = 0; i < set_overrides.size(); ++i) {
    const std::string& assignment = set_overrides[i];
    const int index = static_cast<int>(i) + 1;
    std::size_t equals = assignment.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw ConfigError({"--set", index, 1}, assignment, "expected section.key=value");
    }
    std::string key_path = assignment.substr(0, equals);
    if (!SchemaForKeyPath(kRunSchema, key_path) || key_path.find('.') == std::string::npos) {
      std::string message = "unknown key";
      if (auto near = ClosestMatch(key_path, RunKeyPaths())) message += fmt::format(" (did you mean '{}'?)", *near);
      throw ConfigError({"--set", index, 1}, key_path, message);
    }
    SourceLocation value_location{"--set", index, static_cast<int>(equals) + 2};
    YAML::Node value = ParseYamlText(assignment.substr(equals + 1), "--set");
    if (root.IsMap()) SetRunKey(root, key_path, value);
    source.key_origins[key_path] = value_location;
  }
  return ResolveRunTree(root, source);
}

std::string CanonicalYaml(const RunConfig& config) {
  std::vector<std::pair<std::string, std::string>> fields;
  ForEachField(config, FieldWriter{&fields});
  std::sort(fields.begin(), fields.end());
  std::string out;
  std::string current_section;
  for (const auto& [key_path, text] : fields) {
    auto [section, key] = SplitKeyPath(key_path);
    if (section != current_section) {
      out += section + ":\n";
      current_section = section;
    }
    out += fmt::format("  {}: {}\n", key, text);
  }
  return out;
}

}  // namespace dst::sweep
