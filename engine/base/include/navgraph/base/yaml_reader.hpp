#pragma once

// Reads the keys of a YAML map into the fields of a plain struct, the one way navgraph
// binds a YAML document to a Config (the simulator's scenarios, and any other document
// that is not a graph file; graph files go through the engine's loader and ConfigBinder,
// with the same scalar grammar, navgraph/base/scalar.hpp). Every error is collected, not
// thrown, as "file:line:column: path.key: message", so that one run reports them all; a
// key that no Get or Child asked for is reported as unknown, with the known ones listed.
//
//   std::vector<std::string> errors;
//   base::YamlReader city(root["city"], "city", file, &errors);
//   city.Get("seed", config.seed);        // absent: the field keeps its default
//   city.Get("block_min", config.block_min);
//   city.Finish();                        // unknown keys
//
// Strings may hold ${NAME} variables, replaced from `variables` (unknown names are errors).
// Library navgraph::yaml (yaml-cpp); in the base layer.

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

namespace navgraph::base {

class YamlReader {
 public:
  using Variables = std::map<std::string, std::string>;

  // `file` names the document in messages; `path` is this map's dotted path ("" at the top).
  // `errors` and `variables` must outlive the reader and its children.
  YamlReader(YAML::Node node, std::string path, std::string file, std::vector<std::string>* errors,
             const Variables* variables = nullptr);

  bool present() const { return node_ && node_.IsMap(); }
  bool Has(const char* key) const { return present() && node_[key]; }
  // The node of a key (for the line of a message), or of the map itself.
  YAML::Node At(const char* key) const { return Has(key) ? node_[key] : node_; }

  // Reads `key` into `field` when present; the field keeps its value when absent. Fields:
  // bool, integers (range-checked), floating point, std::string, and fixed-size vectors
  // of numbers written [x, y, ...] (std::array<double, N> or Eigen's fixed vectors).
  template <class T>
  void Get(const char* key, T& field) {
    const YAML::Node v = Take(key);
    if (!v) return;
    if constexpr (std::is_same_v<T, bool>) {
      bool b = false;
      if (ReadBool(v, key, b)) field = b;
    } else if constexpr (std::is_integral_v<T>) {
      long long i = 0;
      if (ReadInteger(v, key, static_cast<long double>(std::numeric_limits<T>::min()),
                      static_cast<long double>(std::numeric_limits<T>::max()), i))
        field = static_cast<T>(i);
    } else if constexpr (std::is_floating_point_v<T>) {
      double d = 0;
      if (ReadNumber(v, key, d)) field = static_cast<T>(d);
    } else if constexpr (std::is_same_v<T, std::string>) {
      ReadString(v, key, field);
    } else if constexpr (requires { T::RowsAtCompileTime; }) {  // an Eigen fixed vector
      std::vector<double> xs;
      if (!ReadVector(v, key, static_cast<std::size_t>(T::RowsAtCompileTime), xs)) return;
      for (int i = 0; i < T::RowsAtCompileTime; ++i) field[i] = xs[static_cast<std::size_t>(i)];
    } else if constexpr (requires { std::tuple_size<T>::value; }) {  // std::array<double, N>
      std::vector<double> xs;
      if (!ReadVector(v, key, std::tuple_size<T>::value, xs)) return;
      for (std::size_t i = 0; i < xs.size(); ++i) field[i] = xs[i];
    } else {
      static_assert(sizeof(T) == 0, "unsupported field type");
    }
  }

  // A list of [x, y] points, each made as Point{x, y} (Eigen::Vector2d, std::array, ...).
  template <class Point>
  void GetPoints(const char* key, std::vector<Point>& out) {
    std::vector<std::array<double, 2>> points;
    if (!ReadPoints(Take(key), key, points)) return;
    out.clear();
    for (const auto& p : points) out.push_back(Point{p[0], p[1]});
  }
  // A list of numbers.
  void GetNumbers(const char* key, std::vector<double>& out);

  // A sub-map. Absent gives an empty reader (every Get leaves its field). With `enabled`,
  // the key may also be `true`/`false` (a section switched on with its defaults, or off);
  // *enabled says which, and is true when a map is given.
  YamlReader Child(const char* key, bool* enabled = nullptr);

  // Reports every key of the map that no Get, GetPoints, GetNumbers or Child asked for.
  void Finish();

  // Adds "file:line:column: path.key: message" (`key` empty: the map's own path).
  void Error(const YAML::Node& at, const std::string& key, const std::string& message) const;

 private:
  YAML::Node Take(const char* key);  // marks the key known; its node, or null when absent
  std::string Join(const std::string& key) const;
  bool ReadBool(const YAML::Node& v, const char* key, bool& out) const;
  bool ReadNumber(const YAML::Node& v, const char* key, double& out) const;
  bool ReadInteger(const YAML::Node& v, const char* key, long double lo, long double hi,
                   long long& out) const;
  void ReadString(const YAML::Node& v, const char* key, std::string& out) const;
  bool ReadVector(const YAML::Node& v, const char* key, std::size_t size,
                  std::vector<double>& out) const;
  bool ReadPoints(const YAML::Node& v, const char* key,
                  std::vector<std::array<double, 2>>& out) const;
  std::string Expand(const YAML::Node& at, const std::string& key, const std::string& s) const;

  YAML::Node node_;
  std::string path_;
  std::string file_;
  std::vector<std::string>* errors_;
  const Variables* variables_;
  std::set<std::string> known_;
};

}  // namespace navgraph::base
