#include "navgraph/base/yaml_reader.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>

#include "navgraph/base/scalar.hpp"

namespace navgraph::base {
namespace {

// Numbers of a YAML list, or nothing when it is not a list of numbers.
bool Numbers(const YAML::Node& v, std::vector<double>& out) {
  if (!v.IsSequence()) return false;
  out.clear();
  for (const auto& x : v) {
    const auto d = x.IsScalar() ? ParseNumber(x.Scalar()) : std::nullopt;
    if (!d) return false;
    out.push_back(*d);
  }
  return true;
}

bool IsVariableName(const std::string& name) {
  return !name.empty() && !std::isdigit(static_cast<unsigned char>(name[0])) &&
         std::all_of(name.begin(), name.end(), [](char c) {
           return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
         });
}

}  // namespace

YamlReader::YamlReader(YAML::Node node, std::string path, std::string file,
                       std::vector<std::string>* errors, const Variables* variables)
    : node_(std::move(node)),
      path_(std::move(path)),
      file_(std::move(file)),
      errors_(errors),
      variables_(variables) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    Error(node_, "", "expected a map of keys");
    node_ = YAML::Node();
  }
}

void YamlReader::GetNumbers(const char* key, std::vector<double>& out) {
  const YAML::Node v = Take(key);
  if (v && !Numbers(v, out)) Error(v, key, "expected a list of numbers");
}

YamlReader YamlReader::Child(const char* key, bool* enabled) {
  known_.insert(key);
  YAML::Node v = present() ? node_[key] : YAML::Node();
  if (enabled && v && v.IsScalar()) {
    if (const auto b = ParseBool(v.Scalar())) {
      *enabled = *b;
      return YamlReader(YAML::Node(), Join(key), file_, errors_, variables_);
    }
  }
  if (enabled && v) *enabled = true;
  return YamlReader(v, Join(key), file_, errors_, variables_);
}

void YamlReader::Finish() {
  if (!present()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.Scalar();
    if (known_.count(k)) continue;
    std::string list;
    for (const auto& n : known_) list += (list.empty() ? "" : ", ") + n;
    Error(kv.first, k, "unknown key (known here: " + list + ")");
  }
}

void YamlReader::Error(const YAML::Node& at, const std::string& key,
                       const std::string& message) const {
  std::ostringstream s;
  s << file_;
  if (at.Mark().line >= 0) s << ":" << at.Mark().line + 1 << ":" << at.Mark().column + 1;
  const std::string where = key.empty() ? path_ : Join(key);
  s << ": " << (where.empty() ? "" : where + ": ") << message;
  errors_->push_back(s.str());
}

YAML::Node YamlReader::Take(const char* key) {
  known_.insert(key);
  if (!present() || !node_[key]) return YAML::Node(YAML::NodeType::Undefined);
  return node_[key];
}

std::string YamlReader::Join(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool YamlReader::ReadBool(const YAML::Node& v, const char* key, bool& out) const {
  const auto b = v.IsScalar() ? ParseBool(v.Scalar()) : std::nullopt;
  if (!b) {
    Error(v, key, "expected true or false");
    return false;
  }
  out = *b;
  return true;
}

bool YamlReader::ReadNumber(const YAML::Node& v, const char* key, double& out) const {
  const auto d = v.IsScalar() ? ParseNumber(v.Scalar()) : std::nullopt;
  if (!d) {
    Error(v, key, "expected a number");
    return false;
  }
  out = *d;
  return true;
}

bool YamlReader::ReadInteger(const YAML::Node& v, const char* key, long double lo, long double hi,
                             long long& out) const {
  const auto i = v.IsScalar() ? ParseInteger(v.Scalar()) : std::nullopt;
  if (!i) {
    Error(v, key, "expected an integer");
    return false;
  }
  if (static_cast<long double>(*i) < lo || static_cast<long double>(*i) > hi) {
    Error(v, key, "out of range");
    return false;
  }
  out = *i;
  return true;
}

void YamlReader::ReadString(const YAML::Node& v, const char* key, std::string& out) const {
  if (!v.IsScalar()) return Error(v, key, "expected a string");
  out = Expand(v, key, v.Scalar());
}

bool YamlReader::ReadVector(const YAML::Node& v, const char* key, std::size_t size,
                            std::vector<double>& out) const {
  if (Numbers(v, out) && out.size() == size) return true;
  static const char* const kNames[] = {"[x]", "[x, y]", "[x, y, z]", "[x, y, z, w]"};
  Error(v, key,
        size >= 1 && size <= 4 ? std::string("expected ") + kNames[size - 1]
                               : "expected a list of " + std::to_string(size) + " numbers");
  return false;
}

bool YamlReader::ReadPoints(const YAML::Node& v, const char* key,
                            std::vector<std::array<double, 2>>& out) const {
  if (!v) return false;
  if (!v.IsSequence()) {
    Error(v, key, "expected a list of [x, y] points");
    return false;
  }
  for (const auto& p : v) {
    std::vector<double> xs;
    if (!Numbers(p, xs) || xs.size() != 2) {
      Error(p, key, "expected [x, y]");
      return false;
    }
    out.push_back({xs[0], xs[1]});
  }
  return true;
}

// ${NAME} (NAME = [A-Za-z_][A-Za-z0-9_]*) replaced by the variable; other text kept.
std::string YamlReader::Expand(const YAML::Node& at, const std::string& key,
                               const std::string& s) const {
  std::string out;
  size_t i = 0;
  while (i < s.size()) {
    const size_t open = s.find("${", i);
    if (open == std::string::npos) break;
    const size_t close = s.find('}', open + 2);
    const std::string name =
        close == std::string::npos ? std::string() : s.substr(open + 2, close - open - 2);
    if (!IsVariableName(name)) {  // not a variable: the text stays as it is
      out += s.substr(i, open + 2 - i);
      i = open + 2;
      continue;
    }
    out += s.substr(i, open - i);
    const auto found = variables_ ? variables_->find(name) : Variables::const_iterator();
    if (!variables_ || found == variables_->end())
      Error(at, key, "unknown variable ${" + name + "}");
    else
      out += found->second;
    i = close + 1;
  }
  return out + s.substr(std::min(i, s.size()));
}

}  // namespace navgraph::base
