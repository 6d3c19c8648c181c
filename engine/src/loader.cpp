// YAML graph loading: includes, ${var} substitution, overrides, then validation
// against the registry. Every problem becomes a Diagnostic with file:line and the
// node/key path; all problems of all files are collected before returning.

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "navgraph/base/read_file.hpp"
#include "navgraph/base/scalar.hpp"
#include "navgraph/engine/graph_spec.hpp"

namespace navgraph::engine {

std::string SourceLocation::ToString() const {
  std::string s = file.empty() ? "<graph>" : file;
  if (line > 0) s += ":" + std::to_string(line);
  if (column > 0) s += ":" + std::to_string(column);
  return s;
}

std::string Diagnostic::ToString() const {
  return where.ToString() + ": error: " + (path.empty() ? "" : path + ": ") + message;
}

const char* OnErrorName(OnError e) { return e == OnError::kSkip ? "skip" : "stop"; }
const char* QueuePolicyName(QueuePolicy p) {
  return p == QueuePolicy::kBlock ? "block" : "drop_oldest";
}

const NodeSpec* GraphSpec::FindNode(const std::string& name) const {
  for (const auto& n : nodes) {
    if (n.name == name) return &n;
  }
  return nullptr;
}

namespace {

// A scalar (or not) from the YAML with variables expanded.
struct RawValue {
  std::string text;
  bool is_scalar = true;
  std::string shape;  // "map", "sequence", "null" when not a scalar
  SourceLocation where;
  bool failed = false;  // variable expansion failed (already reported)
};

struct RawNode {
  std::string name;
  SourceLocation where;
  std::optional<RawValue> type;
  std::vector<std::pair<std::string, RawValue>> params;  // in file order
  std::map<std::string, SourceLocation> param_keys;
  std::optional<RawValue> concurrency, on_error;
  std::optional<RawValue> join_policy, join_tolerance, join_history;
  SourceLocation join_where;
};

struct RawRecord {
  SourceLocation where;
  std::optional<RawValue> file, compression, chunk_size;
  std::vector<RawValue> ports;
};

struct RawEdge {
  std::string text;  // "a.p -> b.q"
  std::optional<RawValue> queue, policy;
  SourceLocation where;
  std::string path;
};

std::string Hint(const std::string& word, const std::vector<std::string>& candidates) {
  auto close = ClosestMatches(word, candidates);
  if (close.empty()) return "";
  std::string s = " (did you mean ";
  for (size_t i = 0; i < close.size(); ++i) s += (i ? ", '" : "'") + close[i] + "'";
  return s + "?)";
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// Records where a YAML document starts and whether it is nothing but a null: enough to
// count documents without building nodes.
struct DocumentProbe : YAML::EventHandler {
  YAML::Mark start;
  bool only_null = true;
  void OnDocumentStart(const YAML::Mark& mark) override { start = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override { only_null = false; }
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {
    only_null = false;
  }
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    only_null = false;
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    only_null = false;
  }
  void OnMapEnd() override {}
};

class Loader {
 public:
  Loader(const Registry& registry, const LoadOptions& options)
      : registry_(registry), options_(options) {}

  LoadResult LoadFile(const std::filesystem::path& file) {
    result_.graph.file = file.string();
    LoadOne(file, {}, SourceLocation{}, nullptr);
    Finish();
    return std::move(result_);
  }

  LoadResult LoadString(const std::string& yaml, const std::string& name,
                        const std::filesystem::path& base_dir) {
    result_.graph.file = name;
    YAML::Node root;
    if (!ParseOne(yaml, name, root)) {
      return std::move(result_);
    }
    SafeLoadRoot(root, name, base_dir, {});
    Finish();
    return std::move(result_);
  }

 private:
  struct Scope {
    std::string file;
    std::map<std::string, std::string> defaults;  // the file's vars: (unexpanded)
    std::map<std::string, std::string> given;     // from the includer (expanded)
    std::map<std::string, std::string> builtins;  // graph_dir
  };

  void Error(SourceLocation where, std::string path, std::string message) {
    result_.errors.push_back({std::move(where), std::move(path), std::move(message)});
  }

  static SourceLocation Where(const std::string& file, const YAML::Node& n) {
    const YAML::Mark m = n.Mark();
    if (m.is_null()) return {file, 0, 0};
    return {file, m.line + 1, m.column + 1};
  }

  // Resolves ${name}: --set, then what the includer gave, then the file's default,
  // then built-ins. `$${` writes a literal `${`.
  std::optional<std::string> Lookup(const std::string& name, Scope& scope, int depth,
                                    const SourceLocation& where, const std::string& path) {
    used_vars_.insert(name);
    if (auto it = options_.vars.find(name); it != options_.vars.end()) return it->second;
    if (auto it = scope.given.find(name); it != scope.given.end()) return it->second;
    if (auto it = scope.defaults.find(name); it != scope.defaults.end()) {
      if (depth > 16) {
        Error(where, path, "variable '" + name + "' refers to itself");
        return std::nullopt;
      }
      return Expand(it->second, scope, where, path, depth + 1);
    }
    if (auto it = scope.builtins.find(name); it != scope.builtins.end()) return it->second;
    std::vector<std::string> known;
    for (const auto& [k, v] : options_.vars) known.push_back(k);
    for (const auto& [k, v] : scope.given) known.push_back(k);
    for (const auto& [k, v] : scope.defaults) known.push_back(k);
    for (const auto& [k, v] : scope.builtins) known.push_back(k);
    Error(where, path,
          "undefined variable ${" + name + "}" + Hint(name, known) +
              "; define it under vars: or pass --set " + name + "=VALUE");
    return std::nullopt;
  }

  std::optional<std::string> Expand(const std::string& text, Scope& scope,
                                    const SourceLocation& where, const std::string& path,
                                    int depth = 0) {
    std::string out;
    bool ok = true;
    for (size_t i = 0; i < text.size();) {
      if (text.compare(i, 3, "$${") == 0) {
        out += "${";
        i += 3;
      } else if (text.compare(i, 2, "${") == 0) {
        const size_t end = text.find('}', i + 2);
        if (end == std::string::npos) {
          Error(where, path, "unterminated ${ in '" + text + "'");
          return std::nullopt;
        }
        const std::string name = text.substr(i + 2, end - i - 2);
        auto value = Lookup(name, scope, depth, where, path);
        if (value)
          out += *value;
        else
          ok = false;
        i = end + 1;
      } else {
        out += text[i++];
      }
    }
    if (!ok) return std::nullopt;
    return out;
  }

  RawValue Value(const YAML::Node& n, Scope& scope, const std::string& path) {
    RawValue v;
    v.where = Where(scope.file, n);
    if (n.IsScalar()) {
      auto text = Expand(n.Scalar(), scope, v.where, path);
      v.failed = !text;
      v.text = text.value_or("");
    } else {
      v.is_scalar = false;
      v.shape = n.IsMap() ? "map" : n.IsSequence() ? "sequence" : "null";
    }
    return v;
  }

  // Checks that `n` is a map and returns its keys with their locations, reporting
  // keys that are not in `allowed` (empty = anything) and duplicates.
  bool CheckMap(const YAML::Node& n, Scope& scope, const std::string& path,
                const std::vector<std::string>& allowed) {
    if (!n.IsMap()) {
      Error(Where(scope.file, n), path, "expected a map");
      return false;
    }
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      const std::string key_path = path.empty() ? key : path + "." + key;
      if (!seen.insert(key).second) {
        Error(Where(scope.file, kv.first), key_path, "duplicate key '" + key + "'");
      }
      if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        Error(Where(scope.file, kv.first), key_path,
              "unknown key '" + key + "'" + Hint(key, allowed) + "; expected one of " +
                  Join(allowed));
      }
    }
    return true;
  }

  void LoadOne(const std::filesystem::path& file, std::map<std::string, std::string> given,
               const SourceLocation& included_from, const std::string* include_path) {
    std::error_code ec;
    const auto canonical = std::filesystem::weakly_canonical(file, ec);
    if (!std::filesystem::is_regular_file(file)) {
      if (include_path) {
        Error(included_from, *include_path, "include file not found: " + file.string());
      } else {
        Error({file.string(), 0, 0}, "", "graph file not found");
      }
      return;
    }
    if (std::find(include_stack_.begin(), include_stack_.end(), canonical) !=
        include_stack_.end()) {
      Error(included_from, include_path ? *include_path : "",
            "include cycle: " + file.string() + " includes itself");
      return;
    }
    YAML::Node root;
    const auto text = base::ReadFile(file);
    if (!text) {
      Error({file.string(), 0, 0}, "", "cannot read the graph file");
      return;
    }
    if (!ParseOne(*text, file.string(), root)) return;
    include_stack_.push_back(canonical);
    SafeLoadRoot(root, file.string(), file.parent_path(), std::move(given));
    include_stack_.pop_back();
  }

  // Parses `text` into `root`; a graph file holds one document.
  //
  // Not YAML::LoadAll: yaml-cpp 0.7 (Debian 12) loops forever, allocating, on some
  // invalid input such as a stray ',' (jbeder/yaml-cpp#1040, fixed upstream by #1319):
  // the parser hands out the same empty document again and again without consuming
  // anything. Documents are counted here one at a time instead, and a document that
  // starts where the previous one did is that parse error.
  bool ParseOne(const std::string& text, const std::string& file, YAML::Node& root) {
    try {
      std::istringstream in(text);
      YAML::Parser parser(in);
      DocumentProbe probe;
      YAML::Mark first;
      for (int doc = 0; doc < 2; ++doc) {
        probe = DocumentProbe();
        if (!parser.HandleNextDocument(probe)) break;
        if (doc == 0) {
          first = probe.start;
          continue;
        }
        if (probe.only_null && probe.start.pos == first.pos) {
          Error({file, probe.start.line + 1, probe.start.column + 1}, "",
                std::string("YAML syntax: unexpected '") +
                    (probe.start.pos >= 0 && static_cast<size_t>(probe.start.pos) < text.size()
                         ? std::string(1, text[probe.start.pos])
                         : std::string("end of file")) +
                    "'");
          return false;
        }
        Error({file, probe.start.line + 1, probe.start.column + 1}, "",
              "a graph file holds one YAML document; this is document 2 (remove the '---')");
        return false;
      }
      root = YAML::Load(text);  // the first document only
    } catch (const YAML::Exception& e) {
      Error({file, e.mark.line + 1, e.mark.column + 1}, "", "YAML syntax: " + e.msg);
      return false;
    }
    return true;
  }

  // yaml-cpp throws on shapes no graph has (a map or list used as a key, say): report
  // it at its position instead of letting it escape.
  void SafeLoadRoot(const YAML::Node& root, const std::string& file,
                    const std::filesystem::path& dir, std::map<std::string, std::string> given) {
    try {
      LoadRoot(root, file, dir, std::move(given));
    } catch (const YAML::Exception& e) {
      Error({file, e.mark.line + 1, e.mark.column + 1}, "", "unexpected YAML structure: " + e.msg);
    }
  }

  void LoadRoot(const YAML::Node& root, const std::string& file, const std::filesystem::path& dir,
                std::map<std::string, std::string> given) {
    Scope scope;
    scope.file = file;
    scope.given = std::move(given);
    std::error_code ec;
    auto abs_dir = std::filesystem::absolute(dir.empty() ? std::filesystem::path(".") : dir, ec);
    scope.builtins["graph_dir"] = abs_dir.lexically_normal().string();
    if (root.IsNull()) {
      Error({file, 1, 1}, "", "empty graph file");
      return;
    }
    if (!CheckMap(root, scope, "",
                  {"navgraph", "description", "vars", "include", "nodes", "edges", "overrides",
                   "record"})) {
      return;
    }
    if (const auto v = root["navgraph"]; v && (!v.IsScalar() || v.Scalar() != "1")) {
      Error(Where(file, v), "navgraph", "unsupported graph format version (this engine reads 1)");
    }
    if (const auto vars = root["vars"]) {
      if (CheckMap(vars, scope, "vars", {})) {
        for (const auto& kv : vars) {
          const std::string k = kv.first.as<std::string>();
          if (!kv.second.IsScalar()) {
            Error(Where(file, kv.second), "vars." + k, "a variable's value must be a scalar");
            continue;
          }
          scope.defaults[k] = kv.second.Scalar();
        }
      }
    }
    if (const auto inc = root["include"]) {
      if (!inc.IsSequence()) {
        Error(Where(file, inc), "include", "expected a list of files");
      } else {
        for (size_t i = 0; i < inc.size(); ++i)
          LoadInclude(inc[i], scope, dir, "include[" + std::to_string(i) + "]");
      }
    }
    if (const auto nodes = root["nodes"]) {
      if (CheckMap(nodes, scope, "nodes", {})) {
        for (const auto& kv : nodes)
          ReadNode(kv.first.as<std::string>(), kv.first, kv.second, scope);
      }
    }
    if (const auto edges = root["edges"]) {
      if (!edges.IsSequence()) {
        Error(Where(file, edges), "edges", "expected a list of 'node.port -> node.port'");
      } else {
        for (size_t i = 0; i < edges.size(); ++i)
          ReadEdge(edges[i], scope, "edges[" + std::to_string(i) + "]");
      }
    }
    if (const auto ov = root["overrides"]) {
      if (CheckMap(ov, scope, "overrides", {})) {
        for (const auto& kv : ov)
          ReadOverride(kv.first.as<std::string>(), kv.first, kv.second, scope);
      }
    }
    if (const auto rec = root["record"]) ReadRecord(rec, scope);
  }

  void ReadRecord(const YAML::Node& n, Scope& scope) {
    if (include_depth_ > 0) {
      Error(Where(scope.file, n), "record",
            "'record' belongs in the top-level graph file, not in an included one");
      return;
    }
    if (!CheckMap(n, scope, "record", {"file", "ports", "compression", "chunk_size"})) return;
    RawRecord rec;
    rec.where = Where(scope.file, n);
    if (auto v = Field(n, "file", scope, "record")) rec.file = v;
    if (auto v = Field(n, "compression", scope, "record")) rec.compression = v;
    if (auto v = Field(n, "chunk_size", scope, "record")) rec.chunk_size = v;
    if (const auto ports = n["ports"]) {
      if (!ports.IsSequence()) {
        Error(Where(scope.file, ports), "record.ports", "expected a list of 'node.port'");
      } else {
        for (size_t i = 0; i < ports.size(); ++i)
          rec.ports.push_back(Value(ports[i], scope, "record.ports[" + std::to_string(i) + "]"));
      }
    }
    raw_record_ = std::move(rec);
  }

  void LoadInclude(const YAML::Node& n, Scope& scope, const std::filesystem::path& dir,
                   const std::string& path) {
    std::map<std::string, std::string> given;
    RawValue file;
    if (n.IsScalar()) {
      file = Value(n, scope, path);
    } else if (n.IsMap()) {
      if (!CheckMap(n, scope, path, {"file", "vars"})) return;
      if (!n["file"]) {
        Error(Where(scope.file, n), path, "include entry needs 'file'");
        return;
      }
      file = Value(n["file"], scope, path + ".file");
      if (const auto vars = n["vars"]) {
        if (CheckMap(vars, scope, path + ".vars", {})) {
          for (const auto& kv : vars) {
            const std::string k = kv.first.as<std::string>();
            RawValue v = Value(kv.second, scope, path + ".vars." + k);
            if (!v.is_scalar) {
              Error(v.where, path + ".vars." + k, "a variable's value must be a scalar");
              continue;
            }
            given[k] = v.text;
          }
        }
      }
    } else {
      Error(Where(scope.file, n), path, "expected a file name or {file, vars}");
      return;
    }
    if (!file.is_scalar) {
      Error(file.where, path, "expected a file name");
      return;
    }
    std::filesystem::path p = file.text;
    if (p.is_relative()) p = dir / p;
    ++include_depth_;
    LoadOne(p, std::move(given), file.where, &path);
    --include_depth_;
  }

  std::optional<RawValue> Field(const YAML::Node& def, const char* key, Scope& scope,
                                const std::string& path) {
    const auto n = def[key];
    if (!n) return std::nullopt;
    return Value(n, scope, path + "." + key);
  }

  void ReadNodeFields(RawNode& node, const YAML::Node& def, Scope& scope, const std::string& path) {
    if (auto v = Field(def, "concurrency", scope, path)) node.concurrency = v;
    if (auto v = Field(def, "on_error", scope, path)) node.on_error = v;
    if (const auto join = def["join"]) {
      node.join_where = Where(scope.file, join);
      if (join.IsScalar()) {
        node.join_policy = Value(join, scope, path + ".join");
      } else if (CheckMap(join, scope, path + ".join", {"policy", "tolerance", "history"})) {
        if (auto v = Field(join, "policy", scope, path + ".join")) node.join_policy = v;
        if (auto v = Field(join, "tolerance", scope, path + ".join")) node.join_tolerance = v;
        if (auto v = Field(join, "history", scope, path + ".join")) node.join_history = v;
      }
    }
    if (const auto params = def["params"]) {
      if (params.IsNull()) return;
      if (CheckMap(params, scope, path + ".params", {})) {
        for (const auto& kv : params) {
          const std::string key = kv.first.as<std::string>();
          RawValue v = Value(kv.second, scope, path + ".params." + key);
          node.param_keys[key] = Where(scope.file, kv.first);
          auto it = std::find_if(node.params.begin(), node.params.end(),
                                 [&](const auto& p) { return p.first == key; });
          if (it != node.params.end())
            it->second = v;
          else
            node.params.emplace_back(key, v);
        }
      }
    }
  }

  void ReadNode(const std::string& name, const YAML::Node& key, const YAML::Node& def,
                Scope& scope) {
    const std::string path = "nodes." + name;
    const SourceLocation where = Where(scope.file, key);
    if (auto it = node_index_.find(name); it != node_index_.end()) {
      Error(where, path,
            "duplicate node name '" + name + "' (first defined at " +
                raw_nodes_[it->second].where.ToString() +
                "); use overrides: to change an included node");
      return;
    }
    const bool valid_name = !name.empty() && name.size() <= 64 &&
                            std::all_of(name.begin(), name.end(), [](unsigned char c) {
                              return std::isalnum(c) || c == '_' || c == '-';
                            });
    if (!valid_name) {
      Error(where, path,
            "node name '" + name.substr(0, 80) + "' must be 1 to 64 letters, digits, '_' and '-'");
      return;
    }
    if (!CheckMap(def, scope, path, {"type", "params", "concurrency", "on_error", "join"})) return;
    RawNode node;
    node.name = name;
    node.where = where;
    node.type = Field(def, "type", scope, path);
    if (!node.type) Error(where, path, "node needs a 'type'");
    ReadNodeFields(node, def, scope, path);
    node_index_[name] = raw_nodes_.size();
    raw_nodes_.push_back(std::move(node));
  }

  void ReadOverride(const std::string& name, const YAML::Node& key, const YAML::Node& def,
                    Scope& scope) {
    const std::string path = "overrides." + name;
    auto it = node_index_.find(name);
    if (it == node_index_.end()) {
      std::vector<std::string> names;
      for (const auto& n : raw_nodes_) names.push_back(n.name);
      Error(Where(scope.file, key), path,
            "override of unknown node '" + name + "'" + Hint(name, names));
      return;
    }
    if (!CheckMap(def, scope, path, {"params", "concurrency", "on_error", "join"})) return;
    ReadNodeFields(raw_nodes_[it->second], def, scope, path);
  }

  void ReadEdge(const YAML::Node& n, Scope& scope, const std::string& path) {
    RawEdge edge;
    edge.path = path;
    edge.where = Where(scope.file, n);
    if (n.IsScalar()) {
      edge.text = Expand(n.Scalar(), scope, edge.where, path).value_or("");
    } else if (n.IsMap()) {
      if (!CheckMap(n, scope, path, {"from", "to", "queue", "policy"})) return;
      auto from = Field(n, "from", scope, path);
      auto to = Field(n, "to", scope, path);
      if (!from || !to || !from->is_scalar || !to->is_scalar) {
        Error(edge.where, path, "an edge map needs 'from: node.port' and 'to: node.port'");
        return;
      }
      edge.text = from->text + " -> " + to->text;
      edge.queue = Field(n, "queue", scope, path);
      edge.policy = Field(n, "policy", scope, path);
    } else {
      Error(edge.where, path, "expected 'node.port -> node.port' or {from, to, queue, policy}");
      return;
    }
    raw_edges_.push_back(std::move(edge));
  }

  // ---- validation -----------------------------------------------------------

  std::optional<ParamValue> Convert(const ParamSpec& spec, const RawValue& v,
                                    const std::string& path) {
    if (v.failed) return std::nullopt;
    if (!v.is_scalar) {
      Error(v.where, path,
            "expected a " + std::string(ParamTypeName(spec.type)) + ", got a " + v.shape);
      return std::nullopt;
    }
    const std::string& t = v.text;
    auto range_check = [&](double x) -> bool {
      if ((spec.min && x < *spec.min) || (spec.max && x > *spec.max)) {
        std::string r = "[" + (spec.min ? FormatParamValue(*spec.min) : "-inf") + ", " +
                        (spec.max ? FormatParamValue(*spec.max) : "inf") + "]";
        Error(v.where, path,
              "value " + t + " is out of range " + r + (spec.unit.empty() ? "" : " " + spec.unit));
        return false;
      }
      return true;
    };
    switch (spec.type) {
      case ParamType::kBool:
        if (const auto b = base::ParseBool(t)) return ParamValue{*b};
        Error(v.where, path, "expected a bool (true/false), got '" + t + "'");
        return std::nullopt;
      case ParamType::kInt: {
        const auto x = base::ParseInteger(t);
        if (!x) {
          Error(v.where, path, "expected an integer, got '" + t + "'");
          return std::nullopt;
        }
        if (!range_check(static_cast<double>(*x))) return std::nullopt;
        return ParamValue{*x};
      }
      case ParamType::kDouble: {
        const auto x = base::ParseNumber(t);
        if (!x) {
          Error(v.where, path, "expected a number, got '" + t + "'");
          return std::nullopt;
        }
        if (!range_check(*x)) return std::nullopt;
        return ParamValue{*x};
      }
      case ParamType::kString:
        return ParamValue{t};
      case ParamType::kEnum:
        if (std::find(spec.choices.begin(), spec.choices.end(), t) == spec.choices.end()) {
          Error(v.where, path,
                "'" + t + "' is not one of " + Join(spec.choices) + Hint(t, spec.choices));
          return std::nullopt;
        }
        return ParamValue{t};
    }
    return std::nullopt;
  }

  void ValidateNode(const RawNode& raw) {
    const std::string path = "nodes." + raw.name;
    if (!raw.type || raw.type->failed) return;
    NodeSpec spec;
    spec.name = raw.name;
    spec.where = raw.where;
    if (!raw.type->is_scalar) {
      Error(raw.type->where, path + ".type", "expected a node type name");
      return;
    }
    spec.kind = raw.type->text;
    spec.type = registry_.Find(spec.kind);
    if (!spec.type) {
      std::vector<std::string> kinds;
      for (const auto* t : registry_.All()) kinds.push_back(t->kind);
      std::string hint = Hint(spec.kind, kinds);
      Error(raw.type->where, path + ".type",
            "unknown node type '" + spec.kind + "'" +
                (hint.empty() ? "; known types: " + Join(kinds) : hint));
      return;
    }
    const NodeType& type = *spec.type;
    std::vector<std::string> keys;
    for (const auto& p : type.params) keys.push_back(p.key);
    for (const auto& [key, value] : raw.params) {
      const ParamSpec* p = type.FindParam(key);
      const std::string ppath = path + ".params." + key;
      if (!p) {
        const std::string hint = Hint(key, keys);
        Error(raw.param_keys.at(key), ppath,
              "unknown parameter '" + key + "' of " + type.kind +
                  (hint.empty()
                       ? (keys.empty() ? " (it has no parameters)" : "; parameters: " + Join(keys))
                       : hint));
        continue;
      }
      if (auto v = Convert(*p, value, ppath)) spec.params.Set(key, *v);
    }
    for (const auto& p : type.params) {
      if (spec.params.Has(p.key)) continue;
      const bool given = std::any_of(raw.params.begin(), raw.params.end(),
                                     [&](const auto& kv) { return kv.first == p.key; });
      if (p.required && !given) {
        Error(raw.where, path + ".params." + p.key,
              "missing required parameter '" + p.key + "' (" + p.description + ")");
      }
      if (!given) spec.params.Set(p.key, p.default_value);
    }
    if (type.check && spec.params.values().size() == type.params.size()) {
      try {
        if (std::string msg = type.check(spec.params); !msg.empty())
          Error(raw.where, path + ".params", msg);
      } catch (const std::exception& e) {
        Error(raw.where, path + ".params", e.what());
      }
    }
    spec.concurrency = type.concurrency;
    if (raw.concurrency) {
      const auto& v = *raw.concurrency;
      if (v.text == "serial") {
        spec.concurrency = Concurrency::kSerial;
      } else if (v.text == "parallel") {
        if (!type.parallel_safe) {
          Error(v.where, path + ".concurrency", type.kind + " is stateful and runs serial only");
        }
        spec.concurrency = Concurrency::kParallel;
      } else {
        Error(v.where, path + ".concurrency", "expected serial or parallel, got '" + v.text + "'");
      }
    }
    if (raw.on_error) {
      const auto& v = *raw.on_error;
      if (v.text == "skip")
        spec.on_error = OnError::kSkip;
      else if (v.text == "stop")
        spec.on_error = OnError::kStop;
      else
        Error(v.where, path + ".on_error", "expected skip or stop, got '" + v.text + "'");
    }
    spec.join.policy = type.inputs.size() > 1 ? type.join : JoinPolicy::kNone;
    if (raw.join_policy || raw.join_tolerance || raw.join_history) {
      if (type.inputs.size() < 2) {
        Error(raw.join_where, path + ".join", type.kind + " has a single input: nothing to join");
      }
      if (raw.join_policy) {
        const auto& v = *raw.join_policy;
        static const std::vector<std::string> kPolicies{"none", "exact", "nearest", "latest"};
        if (v.text == "none")
          spec.join.policy = JoinPolicy::kNone;
        else if (v.text == "exact")
          spec.join.policy = JoinPolicy::kExactSequence;
        else if (v.text == "nearest")
          spec.join.policy = JoinPolicy::kNearestStamp;
        else if (v.text == "latest")
          spec.join.policy = JoinPolicy::kLatest;
        else
          Error(v.where, path + ".join.policy",
                "'" + v.text + "' is not one of " + Join(kPolicies) + Hint(v.text, kPolicies));
      }
      if (raw.join_tolerance) {
        ParamSpec tol{"tolerance", ParamType::kDouble, "s", 0.0, false, 0.0, 3600.0, {}, ""};
        if (auto v = Convert(tol, *raw.join_tolerance, path + ".join.tolerance"))
          spec.join.tolerance_s = std::get<double>(*v);
      }
      if (raw.join_history) {
        ParamSpec h{"history", ParamType::kInt, "", int64_t{0}, false, 1.0, 100000.0, {}, ""};
        if (auto v = Convert(h, *raw.join_history, path + ".join.history"))
          spec.join.history = static_cast<int>(std::get<int64_t>(*v));
      }
    }
    if (spec.concurrency == Concurrency::kParallel && spec.join.policy != JoinPolicy::kNone) {
      Error(raw.concurrency ? raw.concurrency->where : raw.where, path + ".concurrency",
            "a node that joins its inputs (join: " + std::string(JoinPolicyName(spec.join.policy)) +
                ") runs serial: sets are formed in arrival order");
    }
    result_.graph.nodes.push_back(std::move(spec));
  }

  struct Endpoint {
    std::string node, port;
  };

  std::optional<Endpoint> ParseEndpoint(const std::string& s) {
    auto trim = [](std::string x) {
      x.erase(0, x.find_first_not_of(" \t"));
      x.erase(x.find_last_not_of(" \t") + 1);
      return x;
    };
    const std::string t = trim(s);
    const size_t dot = t.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == t.size() ||
        t.find('.', dot + 1) != std::string::npos) {
      return std::nullopt;
    }
    return Endpoint{t.substr(0, dot), t.substr(dot + 1)};
  }

  void ValidateEdge(const RawEdge& raw) {
    const size_t arrow = raw.text.find("->");
    std::optional<Endpoint> from, to;
    if (arrow != std::string::npos) {
      from = ParseEndpoint(raw.text.substr(0, arrow));
      to = ParseEndpoint(raw.text.substr(arrow + 2));
    }
    if (!from || !to) {
      Error(raw.where, raw.path,
            "malformed edge '" + raw.text + "'; expected 'node.port -> node.port'");
      return;
    }
    EdgeSpec edge;
    edge.from_node = from->node;
    edge.from_port = from->port;
    edge.to_node = to->node;
    edge.to_port = to->port;
    edge.where = raw.where;
    const std::string path = raw.path + " (" + edge.ToString() + ")";
    std::vector<std::string> names;
    for (const auto& n : raw_nodes_) names.push_back(n.name);
    auto lookup = [&](const std::string& name) -> const NodeSpec* {
      const NodeSpec* n = result_.graph.FindNode(name);
      if (!n && !node_index_.count(name)) {
        Error(raw.where, path, "unknown node '" + name + "'" + Hint(name, names));
      }
      return n;  // null also when the node exists but failed validation
    };
    const NodeSpec* src = lookup(edge.from_node);
    const NodeSpec* dst = lookup(edge.to_node);
    // The output (or input) port `name` of `node`, or an error listing the ones it has.
    auto find_port = [&](const NodeSpec* node, const std::string& name,
                         bool output) -> const PortSpec* {
      if (!node) return nullptr;
      const std::vector<PortSpec>& ports = output ? node->type->outputs : node->type->inputs;
      const std::string direction = output ? "output" : "input";
      std::vector<std::string> port_names;
      for (const auto& p : ports) {
        if (p.name == name) return &p;
        port_names.push_back(p.name);
      }
      const std::string hint = Hint(name, port_names);
      Error(raw.where, path,
            "node '" + node->name + "' (" + node->kind + ") has no " + direction + " port '" +
                name + "'" +
                (hint.empty() ? "; " + direction + "s: " +
                                    (port_names.empty() ? std::string("none") : Join(port_names))
                              : hint));
      return nullptr;
    };
    const PortSpec* out = find_port(src, edge.from_port, true);
    const PortSpec* in = find_port(dst, edge.to_port, false);
    if (out && in && out->type != in->type) {
      Error(raw.where, path,
            "port type mismatch: " + edge.from_node + "." + edge.from_port + " sends " +
                std::string(out->type->name) + " but " + edge.to_node + "." + edge.to_port +
                " takes " + std::string(in->type->name));
    }
    if (raw.queue) {
      ParamSpec q{"queue", ParamType::kInt, "", int64_t{0}, false, 1.0, 1e6, {}, ""};
      if (auto v = Convert(q, *raw.queue, raw.path + ".queue"))
        edge.queue = static_cast<int>(std::get<int64_t>(*v));
    }
    if (raw.policy) {
      const auto& v = *raw.policy;
      static const std::vector<std::string> kPolicies{"block", "drop_oldest"};
      if (v.text == "block")
        edge.policy = QueuePolicy::kBlock;
      else if (v.text == "drop_oldest")
        edge.policy = QueuePolicy::kDropOldest;
      else
        Error(v.where, raw.path + ".policy",
              "'" + v.text + "' is not one of block, drop_oldest" + Hint(v.text, kPolicies));
    }
    if (out && in) {
      for (const auto& e : result_.graph.edges) {
        if (e.ToString() == edge.ToString()) {
          Error(raw.where, path,
                "duplicate edge (first at " + e.where.ToString() +
                    "): every message would arrive twice");
          return;
        }
      }
      result_.graph.edges.push_back(std::move(edge));
    }
  }

  void ValidateRecord(const RawRecord& raw) {
    RecordSpec& rec = result_.graph.record;
    rec.present = true;
    rec.where = raw.where;
    if (raw.file) {
      if (!raw.file->is_scalar)
        Error(raw.file->where, "record.file", "expected a file name");
      else
        rec.file = raw.file->text;
    }
    if (raw.compression) {
      static const std::vector<std::string> kNames{"none", "zstd", "lz4"};
      const auto& v = *raw.compression;
      if (std::find(kNames.begin(), kNames.end(), v.text) == kNames.end())
        Error(v.where, "record.compression",
              "'" + v.text + "' is not one of none, zstd, lz4" + Hint(v.text, kNames));
      else
        rec.compression = v.text;
    }
    if (raw.chunk_size) {
      ParamSpec q{"chunk_size", ParamType::kInt, "B", int64_t{0}, false, 1024.0, 1e9, {}, ""};
      if (auto v = Convert(q, *raw.chunk_size, "record.chunk_size"))
        rec.chunk_size = std::get<int64_t>(*v);
    }
    for (size_t i = 0; i < raw.ports.size(); ++i) {
      const RawValue& v = raw.ports[i];
      const std::string path = "record.ports[" + std::to_string(i) + "]";
      const auto ep = v.is_scalar ? ParseEndpoint(v.text) : std::nullopt;
      if (!ep) {
        Error(v.where, path, "expected 'node.port', got '" + v.text + "'");
        continue;
      }
      std::vector<std::string> names;
      for (const auto& n : raw_nodes_) names.push_back(n.name);
      const NodeSpec* node = result_.graph.FindNode(ep->node);
      if (!node) {
        if (!node_index_.count(ep->node))
          Error(v.where, path, "unknown node '" + ep->node + "'" + Hint(ep->node, names));
        continue;
      }
      std::vector<std::string> outputs;
      for (const auto& p : node->type->outputs) outputs.push_back(p.name);
      if (node->type->OutputIndex(ep->port) < 0) {
        const std::string hint = Hint(ep->port, outputs);
        Error(
            v.where, path,
            "node '" + node->name + "' (" + node->kind + ") has no output port '" + ep->port + "'" +
                (hint.empty() ? "; outputs: " + (outputs.empty() ? "none" : Join(outputs)) : hint));
        continue;
      }
      const bool duplicate = std::any_of(rec.ports.begin(), rec.ports.end(), [&](const PortRef& p) {
        return p.node == ep->node && p.port == ep->port;
      });
      if (duplicate) {
        Error(v.where, path, "'" + v.text + "' is listed twice");
        continue;
      }
      rec.ports.push_back(PortRef{ep->node, ep->port, v.where});
    }
  }

  void ValidateTopology() {
    auto& g = result_.graph;
    // Required inputs must be connected.
    for (const auto& n : g.nodes) {
      for (const auto& p : n.type->inputs) {
        if (!p.required) continue;
        const bool connected = std::any_of(g.edges.begin(), g.edges.end(), [&](const EdgeSpec& e) {
          return e.to_node == n.name && e.to_port == p.name;
        });
        if (!connected) {
          Error(n.where, "nodes." + n.name,
                "required input '" + p.name + "' <" + std::string(p.type->name) +
                    "> is not connected");
        }
      }
    }
    // Cycles: depth-first search; report each cycle once with its path.
    std::map<std::string, std::vector<const EdgeSpec*>> out;
    for (const auto& e : g.edges) out[e.from_node].push_back(&e);
    std::map<std::string, int> state;  // 0 new, 1 on stack, 2 done
    std::vector<std::string> stack;
    std::function<void(const std::string&)> visit = [&](const std::string& n) {
      state[n] = 1;
      stack.push_back(n);
      for (const EdgeSpec* e : out[n]) {
        if (state[e->to_node] == 1) {
          auto it = std::find(stack.begin(), stack.end(), e->to_node);
          std::string cycle;
          for (; it != stack.end(); ++it) cycle += *it + " -> ";
          Error(e->where, "edges", "cycle in the graph: " + cycle + e->to_node);
        } else if (state[e->to_node] == 0) {
          visit(e->to_node);
        }
      }
      stack.pop_back();
      state[n] = 2;
    };
    for (const auto& n : g.nodes) {
      if (state[n.name] == 0) visit(n.name);
    }
    const bool has_source = std::any_of(g.nodes.begin(), g.nodes.end(),
                                        [](const NodeSpec& n) { return n.type->is_source(); });
    if (!g.nodes.empty() && !has_source && result_.errors.empty()) {
      Error({g.file, 0, 0}, "nodes", "the graph has no source node: nothing would run");
    }
    if (raw_nodes_.empty() && result_.errors.empty())
      Error({g.file, 0, 0}, "nodes", "the graph has no nodes");
  }

  void Finish() {
    for (const auto& [name, value] : options_.vars) {
      if (!used_vars_.count(name) && name != "out") {
        Error({result_.graph.file, 0, 0}, "--set " + name,
              "no graph file uses ${" + name + "}: check the name");
      }
    }
    for (const auto& raw : raw_nodes_) ValidateNode(raw);
    for (const auto& raw : raw_edges_) ValidateEdge(raw);
    if (raw_record_) ValidateRecord(*raw_record_);
    if (result_.graph.nodes.size() == raw_nodes_.size()) ValidateTopology();
    std::stable_sort(result_.errors.begin(), result_.errors.end(),
                     [](const Diagnostic& a, const Diagnostic& b) {
                       return std::tie(a.where.file, a.where.line, a.where.column) <
                              std::tie(b.where.file, b.where.line, b.where.column);
                     });
  }

  const Registry& registry_;
  const LoadOptions& options_;
  LoadResult result_;
  std::vector<RawNode> raw_nodes_;
  std::map<std::string, size_t> node_index_;
  std::vector<RawEdge> raw_edges_;
  std::optional<RawRecord> raw_record_;
  int include_depth_ = 0;
  std::vector<std::filesystem::path> include_stack_;
  std::set<std::string> used_vars_;
};

}  // namespace

LoadResult LoadGraphFile(const std::filesystem::path& file, const Registry& registry,
                         const LoadOptions& options) {
  return Loader(registry, options).LoadFile(file);
}

LoadResult LoadGraphString(const std::string& yaml, const std::string& name,
                           const Registry& registry, const LoadOptions& options,
                           const std::filesystem::path& base_dir) {
  return Loader(registry, options).LoadString(yaml, name, base_dir);
}

namespace {
std::string EdgeLabel(const GraphSpec& g, const EdgeSpec& e) {
  const NodeSpec* n = g.FindNode(e.from_node);
  const int i = n->type->OutputIndex(e.from_port);
  std::string label =
      e.from_port + " → " + e.to_port + " <" + std::string(n->type->outputs[i].type->name) + ">";
  if (e.policy == QueuePolicy::kDropOldest) label += " drop_oldest";
  return label;
}
}  // namespace

std::string GraphToDot(const GraphSpec& g) {
  std::ostringstream os;
  os << "digraph navgraph {\n  rankdir=LR;\n  node [shape=box, style=rounded];\n";
  for (const auto& n : g.nodes) {
    os << "  \"" << n.name << "\" [label=\"" << n.name << "\\n"
       << n.kind << (n.concurrency == Concurrency::kParallel ? "\\n(parallel)" : "") << "\""
       << (n.type->is_source() ? ", shape=cds" : "") << "];\n";
  }
  for (const auto& e : g.edges) {
    os << "  \"" << e.from_node << "\" -> \"" << e.to_node << "\" [label=\"" << EdgeLabel(g, e)
       << "\"];\n";
  }
  os << "}\n";
  return os.str();
}

std::string GraphToMermaid(const GraphSpec& g) {
  std::ostringstream os;
  os << "flowchart LR\n";
  for (const auto& n : g.nodes) {
    os << "  " << n.name << (n.type->is_source() ? "[/" : "[") << "\"" << n.name << "<br/><small>"
       << n.kind << "</small>\"" << (n.type->is_source() ? "/]" : "]") << "\n";
  }
  for (const auto& e : g.edges) {
    // Mermaid renders labels as HTML: the port type's angle brackets become entities.
    std::string label;
    for (char c : EdgeLabel(g, e))
      label += c == '<' ? "#lt;" : c == '>' ? "#gt;" : std::string(1, c);
    os << "  " << e.from_node << " -->|\"" << label << "\"| " << e.to_node << "\n";
  }
  return os.str();
}

}  // namespace navgraph::engine
