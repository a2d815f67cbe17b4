#include "dst/sweep/family.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include <fmt/format.h>

#include "family_points.hpp"
#include "identity.hpp"
#include "value_list.hpp"
#include "run_tree.hpp"
#include "schema_validator.hpp"
#include "yaml_scalar.hpp"

namespace dst::sweep {

const char* ToString(Protocol p) { return KeywordOf(p); }

namespace {

// The undotted parameters each protocol understands, and those it requires.
struct ProtocolParameters {
  std::vector<std::string> allowed;
  std::vector<std::string> required;
};

ProtocolParameters ParametersOf(Protocol p) {
  switch (p) {
    case Protocol::kConstPhi: return {{"phi", "rate"}, {"phi", "rate"}};
    case Protocol::kBinary: return {{"frictional_fraction", "J"}, {"frictional_fraction", "J"}};
    case Protocol::kConstFclPd: return {{"fcl", "J"}, {"fcl", "J"}};
    case Protocol::kConstFclGd: return {{"fcl_gd", "J"}, {"fcl_gd", "J"}};
    case Protocol::kDFamily: return {{"D", "alpha", "J0", "J"}, {"D", "alpha", "J0", "J"}};
    case Protocol::kGrid: return {{}, {}};
  }
  return {};
}

SourceLocation At(const std::string& file, const YAML::Node& node) { return NodeLocation(file, node); }

SourceLocation KeyLocation(const std::string& file, const YAML::Node& map, const std::string& key) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (it->first.Scalar() == key) return At(file, it->first);
  }
  return At(file, map);
}

double NumberOf(const YAML::Node& node) { return ReadScalar(node).number; }

// One state point of the family, from the product of values or from points: a
// value node for every axis, where each sits, and where the point as a whole does.
struct StatePoint {
  std::map<std::string, const YAML::Node*> values;
  std::map<std::string, SourceLocation> where;
  std::string key_prefix;  // "values." or "points[i].", before a value's name in errors
  std::string chain_key;   // the values other than J (warm-start chains)
  SourceLocation origin;   // the values key, or the points[i] entry
  std::string origin_key;  // "values" or "points[i]"
};

// The node a protocol parameter sets: a family value stays the user's node (and
// keeps its mark); a derived one is generated.
struct Assignment {
  std::string run_key;
  YAML::Node value;
  SourceLocation location;
  bool generated = false;
};

class FamilyExpander {
 public:
  FamilyExpander(std::string file, const YAML::Node& root, const ExpansionLimits& limits)
      : file_(std::move(file)),
        base_dir_(std::filesystem::path(file_).parent_path().string()),
        root_(root),
        limits_(limits) {}

  Family Expand() {
    Family family;
    family.file = file_;
    family.name = root_["family"].Scalar();
    if (!IsSafeName(family.name)) {
      throw ConfigError(At(file_, root_["family"]), "family",
                        fmt::format("'{}' is not a safe name ([A-Za-z0-9_.-]+, no '..')", family.name));
    }
    // Its table is results/<name>/table.csv (TargetOutput): a name the OS cannot
    // create fails here, not after the runs.
    if (auto problem = ResultsPathProblem(family.name + "/table.csv")) {
      throw ConfigError(At(file_, root_["family"]), "family",
                        fmt::format("a name of {} characters {}", family.name.size(), *problem));
    }
    protocol_location_ = At(file_, root_["protocol"]);
    family.protocol = ReadProtocol(root_["protocol"].Scalar());
    family.warm_start = ReadWarmStart();
    ReadAxes(family.protocol);
    if (root_["points"]) points_ = ReadExtraPoints(file_, root_["points"], axes_);
    ReadOverrides();
    ExpandProduct(family);
    ExpandPoints(family);
    if (!points_.empty()) RefuseRepeatedPoints(family.runs);
    AssignIdentities(family);
    return family;
  }

 private:
  // The schema vets the keyword first; one it accepts that the table lacks is
  // still an error here, never the default.
  Protocol ReadProtocol(const std::string& keyword) const {
    if (auto p = ProtocolFromKeyword(keyword)) return *p;
    std::string known;
    for (const auto& e : kProtocolKeywords) known += std::string(known.empty() ? "" : ", ") + e.keyword;
    throw ConfigError(protocol_location_, "protocol",
                      fmt::format("'{}' is not one of the sweep's protocols ({})", keyword, known));
  }

  WarmStart ReadWarmStart() {
    const YAML::Node w = root_["warm_start"];
    if (!w || w.Scalar() == "none") return WarmStart::kNone;
    if (root_["base"] && root_["base"]["initial"] && root_["base"]["initial"]["from"] &&
        !root_["base"]["initial"]["from"].Scalar().empty()) {
      throw ConfigError(At(file_, w), "warm_start", "cannot be combined with base.initial.from");
    }
    return w.Scalar() == "along J ascending" ? WarmStart::kAlongJAscending : WarmStart::kAlongJDescending;
  }

  void ReadAxes(Protocol protocol) {
    const YAML::Node values = root_["values"];
    values_location_ = KeyLocation(file_, root_, "values");
    ProtocolParameters params = ParametersOf(protocol);
    std::vector<std::string> candidates = params.allowed;
    candidates.insert(candidates.end(), RunKeyPaths().begin(), RunKeyPaths().end());
    std::set<std::string> seen;
    struct PendingAxis {
      std::string name;
      YAML::Node node;
      SourceLocation where;
    };
    std::vector<PendingAxis> pending;
    for (auto it = values.begin(); it != values.end(); ++it) {
      const std::string name = it->first.Scalar();
      const SourceLocation where = At(file_, it->first);
      const bool is_parameter = std::find(params.allowed.begin(), params.allowed.end(), name) != params.allowed.end();
      const bool is_run_key = name.find('.') != std::string::npos &&
                              std::find(RunKeyPaths().begin(), RunKeyPaths().end(), name) != RunKeyPaths().end();
      if (!is_parameter && !is_run_key) {
        std::string message = fmt::format("not a parameter of protocol {}", ToString(protocol));
        if (auto near = ClosestMatch(name, candidates)) {
          message += fmt::format(" (did you mean '{}'?)", *near);
        } else {
          message += fmt::format(" (it takes {}{}section.key run keys)", fmt::join(params.allowed, ", "),
                                 params.allowed.empty() ? "" : ", or ");
        }
        throw ConfigError(where, "values." + name, message);
      }
      seen.insert(name);
      pending.push_back({name, it->second, where});
    }
    // Counted before any value is built: long ranges must fail here, not in bad_alloc.
    std::vector<std::size_t> sizes;
    for (const PendingAxis& axis : pending) sizes.push_back(AxisSize(axis.node));
    CheckLimit(sizes);
    for (const PendingAxis& axis : pending) axes_.push_back(ReadAxis(file_, axis.name, axis.node, axis.where, Limit()));
    for (const std::string& required : params.required) {
      if (!seen.count(required)) {
        throw ConfigError(values_location_, "values." + required,
                          fmt::format("required by protocol {}", ToString(protocol)));
      }
    }
    if (root_["warm_start"] && root_["warm_start"].Scalar() != "none" && !seen.count("J") &&
        !seen.count("control.J")) {
      throw ConfigError(At(file_, root_["warm_start"]), "warm_start", "along J needs a J value list");
    }
  }

  // overrides: [{when: {J: {max: 1.0e-4}}, set: {run.integrator: rkc}}]: run keys set
  // on the runs whose values lie in every range of `when` (inclusive), after base and
  // the value lists, in order. A region of the (J, f_cl/Pd) plane gets its own
  // settings (the integrator, the run length) without splitting the family, so its
  // table and fit stay one; runs outside every region keep their ids.
  struct Override {
    struct Range {
      std::string name;
      double min = -std::numeric_limits<double>::infinity(), max = std::numeric_limits<double>::infinity();
    };
    std::vector<Range> when;
    std::vector<std::pair<std::string, YAML::Node>> set;
    SourceLocation location;
  };

  void ReadOverrides() {
    const YAML::Node list = root_["overrides"];
    if (!list) return;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const YAML::Node o = list[i];
      Override ov;
      ov.location = At(file_, o);
      const std::string where = fmt::format("overrides[{}]", i);
      for (auto it = o["when"].begin(); it != o["when"].end(); ++it) {
        const std::string name = it->first.Scalar();
        const bool is_axis = std::any_of(axes_.begin(), axes_.end(), [&](const Axis& a) { return a.name == name; });
        if (!is_axis)
          throw ConfigError(At(file_, it->first), where + ".when." + name,
                            "not one of this family's values (an override selects runs by their values)");
        Override::Range r;
        r.name = name;
        if (it->second["min"]) r.min = NumberOf(it->second["min"]);
        if (it->second["max"]) r.max = NumberOf(it->second["max"]);
        if (!(r.min <= r.max))
          throw ConfigError(At(file_, it->second), where + ".when." + name, "min must not exceed max");
        ov.when.push_back(r);
      }
      for (auto it = o["set"].begin(); it != o["set"].end(); ++it) {
        const std::string key = it->first.Scalar();
        if (std::find(RunKeyPaths().begin(), RunKeyPaths().end(), key) == RunKeyPaths().end()) {
          std::string message = "not a run key";
          if (auto near = ClosestMatch(key, RunKeyPaths())) message += fmt::format(" (did you mean '{}'?)", *near);
          throw ConfigError(At(file_, it->first), where + ".set." + key, message);
        }
        ov.set.emplace_back(key, it->second);
      }
      overrides_.push_back(std::move(ov));
    }
  }

  void ApplyOverrides(const std::map<std::string, const YAML::Node*>& point, std::vector<Assignment>& assignments) {
    for (const Override& ov : overrides_) {
      const bool selected = std::all_of(ov.when.begin(), ov.when.end(), [&](const Override::Range& r) {
        const double v = NumberOf(*point.at(r.name));
        return v >= r.min && v <= r.max;
      });
      if (!selected) continue;
      for (const auto& [key, value] : ov.set) assignments.push_back({key, value, At(file_, value), false});
    }
  }

  // --max-runs N, else the family's max_runs, else the default; never beyond the
  // hard limit that keeps one family's plan in memory.
  RunLimit Limit() const {
    constexpr const char* kHard = "the most one family may hold, even with --max-runs: split the family";
    if (limits_.command_line_max_runs > 0) {
      if (limits_.command_line_max_runs > kHardMaxRunsPerFamily) return {kHardMaxRunsPerFamily, kHard};
      return {limits_.command_line_max_runs, "raise --max-runs"};
    }
    const std::int64_t from_file = root_["max_runs"] ? *ReadInt64(root_["max_runs"]) : 0;
    const std::size_t asked = from_file > 0 ? static_cast<std::size_t>(from_file) : limits_.max_runs;
    if (asked > kHardMaxRunsPerFamily) return {kHardMaxRunsPerFamily, kHard};
    return {asked, "raise max_runs or pass --max-runs N"};
  }

  // Values of one axis, from its node alone (a range's points, a list's length).
  static std::size_t AxisSize(const YAML::Node& node) {
    if (node.IsScalar()) return 1;
    if (node.IsSequence()) return node.size();
    const std::int64_t points = node["points"] ? ReadInt64(node["points"]).value_or(0) : 0;
    return points > 0 ? static_cast<std::size_t>(points) : 0;
  }

  // The product of the value counts, with overflow checks: long ranges and a few
  // long lists must fail here, before a single value or run is built.
  void CheckLimit(const std::vector<std::size_t>& sizes) {
    const RunLimit limit = Limit();
    std::size_t count = 1;
    bool overflow = false;
    for (std::size_t size : sizes) overflow = overflow || __builtin_mul_overflow(count, size, &count);
    if (overflow || count > limit.runs) {
      throw ConfigError(values_location_, "values",
                        fmt::format("expands to {} runs, more than the limit of {} ({})",
                                    overflow ? "more than 2^64" : std::to_string(count), limit.runs,
                                    limit.how_to_raise));
    }
    const std::size_t points = root_["points"] ? root_["points"].size() : 0;
    if (points > limit.runs - count) {
      throw ConfigError(KeyLocation(file_, root_, "points"), "points",
                        fmt::format("{} points beyond the {} runs of values make {} runs, more than the limit of {} ({})",
                                    points, count, count + points, limit.runs, limit.how_to_raise));
    }
  }

  // Protocol-fixed keys (friction.model, control.mode) must agree with base.
  void Fix(std::vector<Assignment>& out, const std::string& run_key, const std::string& value, Protocol protocol) {
    auto [section, key] = std::pair(run_key.substr(0, run_key.find('.')), run_key.substr(run_key.find('.') + 1));
    const YAML::Node base = root_["base"];
    if (base && base[section] && base[section][key] && base[section][key].Scalar() != value) {
      throw ConfigError(At(file_, base[section][key]), "base." + run_key,
                        fmt::format("'{}' conflicts with protocol {}, which sets {}", base[section][key].Scalar(),
                                    ToString(protocol), value));
    }
    out.push_back({run_key, YAML::Node(value), protocol_location_, true});
  }

  std::vector<Assignment> ProtocolAssignments(Protocol protocol, const StatePoint& state, ControlValues& controls) {
    const std::map<std::string, const YAML::Node*>& point = state.values;
    const std::map<std::string, SourceLocation>& where = state.where;
    std::vector<Assignment> out;
    auto take = [&](const std::string& parameter, const std::string& run_key) {
      out.push_back({run_key, *point.at(parameter), where.at(parameter), false});
    };
    auto derive = [&](const std::string& run_key, double value, const std::string& from_parameter) {
      out.push_back({run_key, NumberNode(value), where.at(from_parameter), true});
    };
    switch (protocol) {
      case Protocol::kConstPhi:
        Fix(out, "control.mode", "volume", protocol);
        take("phi", "control.phi");
        take("rate", "control.rate");
        break;
      case Protocol::kBinary:
        Fix(out, "friction.model", "binary", protocol);
        Fix(out, "control.mode", "pressure", protocol);
        take("frictional_fraction", "friction.frictional_fraction");
        take("J", "control.J");
        break;
      case Protocol::kConstFclPd:
        Fix(out, "friction.model", "clm", protocol);
        Fix(out, "control.mode", "pressure", protocol);
        take("fcl", "friction.fcl");
        take("J", "control.J");
        break;
      case Protocol::kConstFclGd: {
        Fix(out, "friction.model", "clm", protocol);
        Fix(out, "control.mode", "pressure", protocol);
        take("J", "control.J");
        controls.fcl_gd = NumberOf(*point.at("fcl_gd"));
        derive("friction.fcl", controls.fcl_gd * NumberOf(*point.at("J")), "fcl_gd");
        break;
      }
      case Protocol::kDFamily: {
        Fix(out, "friction.model", "clm", protocol);
        Fix(out, "control.mode", "pressure", protocol);
        take("J", "control.J");
        controls.D = NumberOf(*point.at("D"));
        controls.alpha = NumberOf(*point.at("alpha"));
        controls.J0 = NumberOf(*point.at("J0"));
        const double J = NumberOf(*point.at("J"));
        if (!(controls.J0 > 0)) {
          throw ConfigError(where.at("J0"), state.key_prefix + "J0", "must be > 0");
        }
        derive("friction.fcl", controls.D * std::pow(J / controls.J0, -controls.alpha), "D");
        break;
      }
      case Protocol::kGrid: break;
    }
    return out;
  }

  YAML::Node MergedTree(const std::vector<Assignment>& assignments, RunTreeSource& source) {
    // Fresh maps of cloned leaves, each leaf's place in the family file kept in
    // key_origins. Sharing the file's nodes instead made yaml-cpp merge every
    // earlier run's node pool into each new tree (memory::merge): planning grew as
    // the square of the run count (10^4 runs: minutes and gigabytes).
    YAML::Node tree(YAML::NodeType::Map);
    const YAML::Node base = root_["base"];
    if (base && base.IsMap()) {
      for (auto s = base.begin(); s != base.end(); ++s) {
        YAML::Node section(YAML::NodeType::Map);
        if (s->second.IsMap()) {
          for (auto k = s->second.begin(); k != s->second.end(); ++k) {
            const std::string key = k->first.Scalar();
            section[key] = YAML::Clone(k->second);
            source.key_origins[s->first.Scalar() + "." + key] = At(file_, k->second);
          }
        }
        tree[s->first.Scalar()] = section;
      }
    }
    for (const Assignment& a : assignments) {
      SetRunKey(tree, a.run_key, YAML::Clone(a.value));
      source.key_origins[a.run_key] = a.generated || a.value.Mark().is_null() ? a.location : At(file_, a.value);
    }
    return tree;
  }

  static void FillControls(const RunConfig& c, ControlValues& controls) {
    if (c.control.mode == ControlMode::kPressure) {
      controls.J = c.control.J;
      if (HasCriticalLoad(c.friction.model)) {
        controls.fcl = c.friction.fcl;
        controls.fcl_gd = c.friction.fcl / c.control.J;
        controls.rate = c.control.J / c.friction.fcl;
      }
    } else {
      controls.phi_target = c.control.phi;
      controls.rate = c.control.rate;
    }
    if (c.friction.model == FrictionModel::kBinary) controls.frictional_fraction = c.friction.frictional_fraction;
  }

  void ExpandProduct(Family& family) {
    std::vector<std::size_t> index(axes_.size(), 0);
    // Room for every run up front: growing the vector moved each run (a few hundred
    // bytes of strings and numbers) about once more per run, 3 % of planning.
    std::size_t count = axes_.empty() ? 0 : 1;
    for (const Axis& axis : axes_) count *= axis.values.size();  // CheckLimit bounded the product
    family.runs.reserve(count + points_.size());
    // The schema guarantees at least one axis, each with at least one value.
    while (!axes_.empty()) {
      StatePoint state;
      state.key_prefix = "values.";
      state.origin = values_location_;
      state.origin_key = "values";
      for (std::size_t a = 0; a < axes_.size(); ++a) {
        const YAML::Node& v = axes_[a].values[index[a]];
        state.values[axes_[a].name] = &v;
        state.where[axes_[a].name] = v.Mark().is_null() ? axes_[a].location : At(file_, v);
        if (!IsJAxis(axes_[a].name)) state.chain_key += fmt::format("{}={}\n", axes_[a].name, v.Scalar());
      }
      family.runs.push_back(PlanRun(family, state));
      if (!Advance(index)) break;
    }
  }

  // The run of one state point: protocol keys, run-key values, overrides, over base.
  PlannedRun PlanRun(const Family& family, const StatePoint& state) {
    std::vector<std::string> label;
    for (const Axis& axis : axes_) label.push_back(fmt::format("{}={}", axis.name, state.values.at(axis.name)->Scalar()));
    PlannedRun run;
    run.family = family.name;
    run.protocol = family.protocol;
    run.label = fmt::format("{}", fmt::join(label, " "));
    run.chain_key = state.chain_key;
    run.origin = state.origin;
    run.origin_key = state.origin_key;
    std::vector<Assignment> assignments = ProtocolAssignments(family.protocol, state, run.controls);
    for (const Axis& axis : axes_) {
      if (axis.name.find('.') != std::string::npos) {
        assignments.push_back({axis.name, *state.values.at(axis.name), state.where.at(axis.name), false});
      }
    }
    ApplyOverrides(state.values, assignments);
    RunTreeSource source;
    source.origin_file = file_;
    source.base_dir = base_dir_;
    YAML::Node tree = MergedTree(assignments, source);
    run.resolved = ResolveRunTree(tree, source);
    FillControls(run.resolved.config, run.controls);
    return run;
  }

  void ExpandPoints(Family& family) {
    for (const ExtraPoint& point : points_) {
      StatePoint state;
      state.key_prefix = point.key + ".";
      state.origin = point.origin;
      state.origin_key = point.key;
      state.chain_key = ChainKeyOf(point, axes_);
      for (const auto& [name, node] : point.values) {
        state.values[name] = &node;
        state.where[name] = At(file_, node);
      }
      family.runs.push_back(PlanRun(family, state));
    }
  }

  // Odometer over the axes, the last one fastest; false once every point is visited.
  bool Advance(std::vector<std::size_t>& index) const {
    for (std::size_t a = axes_.size(); a-- > 0;) {
      if (++index[a] < axes_[a].values.size()) return true;
      index[a] = 0;
    }
    return false;
  }

  void AssignIdentities(Family& family) {
    if (family.warm_start != WarmStart::kNone) {
      // Chains: runs that share every value but J, ordered by J.
      std::map<std::string, std::vector<std::size_t>> chains;
      for (std::size_t i = 0; i < family.runs.size(); ++i) chains[family.runs[i].chain_key].push_back(i);
      const bool descending = family.warm_start == WarmStart::kAlongJDescending;
      std::vector<PlannedRun> ordered;
      for (auto& [_, members] : chains) {
        std::sort(members.begin(), members.end(), [&](std::size_t a, std::size_t b) {
          double ja = family.runs[a].resolved.config.control.J, jb = family.runs[b].resolved.config.control.J;
          return descending ? ja > jb : ja < jb;
        });
        std::string previous;
        for (std::size_t i : members) {
          PlannedRun run = std::move(family.runs[i]);  // each run is in exactly one chain
          run.warm_start_from_id = previous;
          run.id = RunId(run.resolved, previous);
          previous = run.id;
          ordered.push_back(std::move(run));
        }
      }
      family.runs = std::move(ordered);
    } else {
      for (PlannedRun& run : family.runs) run.id = RunId(run.resolved);
    }
    std::map<std::string, std::string> seen;
    for (const PlannedRun& run : family.runs) {
      auto [it, inserted] = seen.emplace(run.id, run.label);
      if (!inserted) {
        throw ConfigError(run.origin, "values",
                          fmt::format("'{}' and '{}' expand to the same run (id {}); remove the duplicate", it->second,
                                      run.label, run.id));
      }
    }
  }

  std::string file_;
  std::string base_dir_;  // anchors a relative initial.from
  YAML::Node root_;
  ExpansionLimits limits_;
  std::vector<Axis> axes_;
  std::vector<Override> overrides_;
  std::vector<ExtraPoint> points_;
  SourceLocation protocol_location_;
  SourceLocation values_location_;
};

}  // namespace

Family LoadFamilyFile(const std::string& path, const ExpansionLimits& limits) {
  YAML::Node root = ParseYamlFile(path);
  if (!root.IsDefined() || root.IsNull()) throw ConfigError({path, 1, 1}, "", "empty family file");
  if (auto finding = ValidateAgainstSchema(root, "family.schema.json")) {
    RunTreeSource source;
    source.origin_file = path;
    throw ConfigError(LocateKey(source, finding->key_path, finding->mark),
                      finding->key_path.empty() ? "(top level)" : finding->key_path, finding->message);
  }
  return FamilyExpander(path, root, limits).Expand();
}

}  // namespace dst::sweep
