#include "schema_validator.hpp"

#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "embedded_schemas.hpp"
#include "yaml_scalar.hpp"

namespace dst::sweep {

using nlohmann::json;

const json& EmbeddedSchemaJson(const std::string& name) {
  static const std::map<std::string, json> parsed = [] {
    std::map<std::string, json> m;
    for (const EmbeddedSchema& s : EmbeddedSchemas()) m[std::string(s.name)] = json::parse(s.text);
    return m;
  }();
  auto it = parsed.find(name);
  if (it == parsed.end()) throw std::logic_error("no embedded schema named " + name);
  return it->second;
}

namespace {

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// Resolves $ref within the embedded schemas. Each frame remembers its root
// document so "#/definitions/X" refers to the right file.
struct SchemaRef {
  const json* schema;
  const json* root;
};

SchemaRef Deref(SchemaRef s) {
  for (int depth = 0; depth < 16 && s.schema->is_object() && s.schema->contains("$ref"); ++depth) {
    std::string ref = (*s.schema)["$ref"].get<std::string>();
    std::string file = ref.substr(0, ref.find('#'));
    std::string pointer = ref.find('#') == std::string::npos ? "" : ref.substr(ref.find('#') + 1);
    const json* root = file.empty() ? s.root : &EmbeddedSchemaJson(file);
    const json* target = pointer.empty() ? root : &root->at(json::json_pointer(pointer));
    s = {target, root};
  }
  return s;
}

// A schema pattern, compiled once: building a std::regex costs far more than a match.
const std::regex& CompiledPattern(const std::string& pattern) {
  static std::mutex mutex;
  static std::map<std::string, std::regex> compiled;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = compiled.find(pattern);
  if (it == compiled.end()) it = compiled.emplace(pattern, std::regex(pattern)).first;
  return it->second;
}

std::string Quote(const YAML::Node& node) {
  if (node.IsScalar()) return fmt::format("'{}'", node.Scalar());
  return DescribeNodeKind(node);
}

std::string JoinPath(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

bool MatchesType(const YAML::Node& node, const std::string& type) {
  if (type == "object") return node.IsMap();
  if (type == "array") return node.IsSequence();
  if (!node.IsScalar()) return false;
  ScalarReading r = ReadScalar(node);
  if (type == "string") return r.kind != ScalarKind::kNull;
  if (type == "boolean") return r.kind == ScalarKind::kBoolean;
  if (type == "integer") return ReadInt64(node).has_value() || ReadUInt64(node).has_value();
  if (type == "number") return r.kind == ScalarKind::kInteger || r.kind == ScalarKind::kNumber;
  return false;
}

std::vector<std::string> TypesOf(const json& schema) {
  if (!schema.contains("type")) return {};
  const json& t = schema["type"];
  if (t.is_string()) return {t.get<std::string>()};
  std::vector<std::string> out;
  for (const json& x : t) out.push_back(x.get<std::string>());
  return out;
}

std::string FormatLimit(const json& value) {
  if (value.is_number_integer()) return std::to_string(value.get<long long>());
  if (value.is_number_unsigned()) return std::to_string(value.get<unsigned long long>());
  return fmt::format("{}", value.get<double>());
}

class Walker {
 public:
  std::optional<SchemaFinding> Check(const YAML::Node& node, SchemaRef ref, const std::string& path) {
    SchemaRef s = Deref(ref);
    const json& schema = *s.schema;
    if (schema.is_boolean()) {
      if (schema.get<bool>()) return std::nullopt;
      return Finding(node, path, "not allowed here");
    }
    if (schema.contains("anyOf")) return CheckAlternatives(node, s, schema["anyOf"], path);
    if (schema.contains("oneOf")) return CheckAlternatives(node, s, schema["oneOf"], path);

    std::vector<std::string> types = TypesOf(schema);
    if (!types.empty()) {
      bool any = false;
      for (const std::string& t : types) any = any || MatchesType(node, t);
      if (!any) return TypeFinding(node, path, types);
    }
    if (node.IsMap()) return CheckObject(node, s, path);
    if (node.IsSequence()) return CheckArray(node, s, path);
    if (node.IsScalar()) return CheckScalar(node, schema, path);
    return std::nullopt;
  }

 private:
  static SchemaFinding Finding(const YAML::Node& node, const std::string& path, std::string message) {
    return SchemaFinding{path, node.Mark(), std::move(message)};
  }

  static SchemaFinding TypeFinding(const YAML::Node& node, const std::string& path,
                                   const std::vector<std::string>& types) {
    std::string expected;
    for (std::size_t i = 0; i < types.size(); ++i) {
      expected += (i == 0 ? "" : i + 1 == types.size() ? " or " : ", ") +
                  (types[i] == "object" ? std::string("a mapping")
                   : types[i] == "array" ? std::string("a list")
                                         : types[i]);
    }
    if (node.IsScalar() && ReadScalar(node).kind == ScalarKind::kNonFinite) {
      return Finding(node, path, fmt::format("{} must be finite", node.Scalar()));
    }
    std::string got = node.IsScalar() && ReadScalar(node).kind != ScalarKind::kNull
                          ? Quote(node)
                          : DescribeNodeKind(node);
    return Finding(node, path, fmt::format("expected {}, got {}", expected, got));
  }

  std::optional<SchemaFinding> CheckAlternatives(const YAML::Node& node, SchemaRef s,
                                                 const json& branches, const std::string& path) {
    // Report the error of the one branch whose type fits the node, if there is one:
    // "values.J.points: 0 must be >= 1" helps more than "matches no alternative".
    std::vector<SchemaFinding> fitting;
    std::vector<std::string> all_types;
    for (const json& branch : branches) {
      SchemaRef b = Deref({&branch, s.root});
      auto finding = Check(node, b, path);
      if (!finding) return std::nullopt;
      std::vector<std::string> types = TypesOf(*b.schema);
      bool type_fits = types.empty();
      for (const std::string& t : types) {
        type_fits = type_fits || MatchesType(node, t);
        all_types.push_back(t);
      }
      if (type_fits) fitting.push_back(*finding);
    }
    if (fitting.size() == 1) return fitting.front();
    if (fitting.empty() && !all_types.empty()) return TypeFinding(node, path, all_types);
    return Finding(node, path, "matches none of the allowed forms");
  }

  std::optional<SchemaFinding> CheckObject(const YAML::Node& node, SchemaRef s, const std::string& path) {
    const json& schema = *s.schema;
    static const json empty = json::object();
    const json& properties = schema.contains("properties") ? schema["properties"] : empty;
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const YAML::Node key_node = it->first;
      if (!key_node.IsScalar()) return Finding(key_node, path, "keys must be plain words");
      const std::string key = key_node.Scalar();
      const std::string key_path = JoinPath(path, key);
      if (!seen.insert(key).second) return Finding(key_node, key_path, "duplicate key");
      if (properties.contains(key)) {
        if (auto f = Check(it->second, {&properties[key], s.root}, key_path)) {
          // yaml-cpp marks an empty value at the next line: point at its key instead.
          if (it->second.IsNull()) f->mark = key_node.Mark();
          return f;
        }
        continue;
      }
      if (schema.contains("additionalProperties")) {
        const json& extra = schema["additionalProperties"];
        if (extra.is_boolean() && !extra.get<bool>()) {
          std::vector<std::string> known;
          for (auto p = properties.begin(); p != properties.end(); ++p) known.push_back(p.key());
          std::string message = "unknown key";
          if (auto near = ClosestMatch(key, known)) message += fmt::format(" (did you mean '{}'?)", *near);
          else if (!known.empty()) message += fmt::format(" (allowed: {})", fmt::join(known, ", "));
          return Finding(key_node, key_path, message);
        }
        if (extra.is_object()) {
          if (schema.contains("propertyNames") && schema["propertyNames"].contains("pattern")) {
            const std::regex& pattern = CompiledPattern(schema["propertyNames"]["pattern"].get<std::string>());
            if (!std::regex_match(key, pattern)) {
              return Finding(key_node, key_path,
                             fmt::format("'{}' is not an allowed name (must match {})", key,
                                         schema["propertyNames"]["pattern"].get<std::string>()));
            }
          }
          if (auto f = Check(it->second, {&extra, s.root}, key_path)) {
            if (it->second.IsNull()) f->mark = key_node.Mark();
            return f;
          }
        }
      }
    }
    if (schema.contains("required")) {
      for (const json& r : schema["required"]) {
        std::string key = r.get<std::string>();
        if (!seen.count(key)) return Finding(node, JoinPath(path, key), "required key is missing");
      }
    }
    if (schema.contains("minProperties") && seen.size() < schema["minProperties"].get<std::size_t>()) {
      return Finding(node, path, fmt::format("needs at least {} entries", schema["minProperties"].get<int>()));
    }
    return std::nullopt;
  }

  std::optional<SchemaFinding> CheckArray(const YAML::Node& node, SchemaRef s, const std::string& path) {
    const json& schema = *s.schema;
    if (schema.contains("minItems") && node.size() < schema["minItems"].get<std::size_t>()) {
      return Finding(node, path, fmt::format("needs at least {} item(s), got {}",
                                             schema["minItems"].get<int>(), node.size()));
    }
    if (schema.contains("maxItems") && node.size() > schema["maxItems"].get<std::size_t>()) {
      return Finding(node, path, fmt::format("allows at most {} item(s), got {}",
                                             schema["maxItems"].get<int>(), node.size()));
    }
    if (schema.contains("items")) {
      for (std::size_t i = 0; i < node.size(); ++i) {
        if (auto f = Check(node[i], {&schema["items"], s.root}, fmt::format("{}[{}]", path, i))) return f;
      }
    }
    return std::nullopt;
  }

  std::optional<SchemaFinding> CheckScalar(const YAML::Node& node, const json& schema,
                                           const std::string& path) {
    const std::string& text = node.Scalar();
    if (schema.contains("enum")) {
      std::vector<std::string> allowed;
      bool found = false;
      for (const json& e : schema["enum"]) {
        std::string v = e.is_string() ? e.get<std::string>() : e.dump();
        allowed.push_back(v);
        found = found || v == text;
      }
      if (!found) {
        std::string message = fmt::format("'{}' must be one of {}", text, fmt::join(allowed, ", "));
        if (auto near = ClosestMatch(text, allowed)) message += fmt::format(" (did you mean '{}'?)", *near);
        return Finding(node, path, message);
      }
    }
    if (schema.contains("pattern")) {
      const std::regex& pattern = CompiledPattern(schema["pattern"].get<std::string>());
      if (!std::regex_match(text, pattern)) {
        return Finding(node, path, fmt::format("'{}' must match {}", text, schema["pattern"].get<std::string>()));
      }
    }
    if (schema.contains("minLength") && text.size() < schema["minLength"].get<std::size_t>()) {
      return Finding(node, path, "must not be empty");
    }
    ScalarReading r = ReadScalar(node);
    if (r.kind != ScalarKind::kInteger && r.kind != ScalarKind::kNumber) return std::nullopt;
    const double v = r.number;
    struct Bound {
      const char* keyword;
      const char* relation;
      bool (*holds)(double value, double limit);
    };
    static const Bound kBounds[] = {
        {"minimum", ">=", [](double x, double l) { return x >= l; }},
        {"maximum", "<=", [](double x, double l) { return x <= l; }},
        {"exclusiveMinimum", ">", [](double x, double l) { return x > l; }},
        {"exclusiveMaximum", "<", [](double x, double l) { return x < l; }},
    };
    for (const Bound& b : kBounds) {
      if (schema.contains(b.keyword) && !b.holds(v, schema[b.keyword].get<double>())) {
        return Finding(node, path, fmt::format("{} must be {} {}", text, b.relation,
                                               FormatLimit(schema[b.keyword])));
      }
    }
    return std::nullopt;
  }
};

}  // namespace

std::optional<std::string> ClosestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  std::optional<std::string> best;
  std::size_t best_distance = std::max<std::size_t>(1, std::min<std::size_t>(3, word.size() / 3));
  for (const std::string& c : candidates) {
    std::size_t d = EditDistance(word, c);
    if (d <= best_distance && (!best || d < EditDistance(word, *best))) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

std::optional<SchemaFinding> ValidateAgainstSchema(const YAML::Node& node, const std::string& schema_name,
                                                   const std::string& key_prefix) {
  const json& root = EmbeddedSchemaJson(schema_name);
  Walker walker;
  return walker.Check(node, {&root, &root}, key_prefix);
}

const json* SchemaForKeyPath(const std::string& schema_name, const std::string& key_path) {
  const json& root = EmbeddedSchemaJson(schema_name);
  SchemaRef s = Deref({&root, &root});
  std::size_t start = 0;
  while (start <= key_path.size()) {
    std::size_t dot = key_path.find('.', start);
    std::string part = key_path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!s.schema->contains("properties") || !(*s.schema)["properties"].contains(part)) return nullptr;
    s = Deref({&(*s.schema)["properties"][part], s.root});
    if (dot == std::string::npos) return s.schema;
    start = dot + 1;
  }
  return nullptr;
}

}  // namespace dst::sweep
