#pragma once

// The one format of every Validate message, in the algorithms and the drivers alike
// (Ceres's IsValid style): "<field> = <value>. Violated constraint: <constraint>", one
// violation per line.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>

namespace navgraph::base {

// "<field> = <value>. Violated constraint: <constraint>". The value is printed by
// operator<< as its own type (an integer as an integer, a double as %g would), a NaN as
// "nan" whatever its sign bit.
template <typename T>
std::string Violation(std::string_view field, const T& value, std::string_view constraint) {
  std::ostringstream out;
  out << field << " = ";
  if constexpr (std::is_floating_point_v<T>) {
    if (std::isnan(value)) {
      out << "nan";
    } else {
      out << value;
    }
  } else {
    out << value;
  }
  out << ". Violated constraint: " << constraint;
  return out.str();
}

// Appends `line`, after `separator` unless `out` is still empty.
inline void AppendLine(std::ostringstream& out, std::string_view line,
                       std::string_view separator = "\n") {
  if (out.tellp() > 0) out << separator;
  out << line;
}

// Appends Violation(field, value, constraint) on its own line.
template <typename T>
void AddViolation(std::ostringstream& out, std::string_view field, const T& value,
                  std::string_view constraint) {
  AppendLine(out, Violation(field, value, constraint));
}

// Appends the lines of a nested config's Validate message, each prefixed with the nested
// field's path ("icp." + "max_iterations = 0. ..."), so that a message names the full path.
inline void AppendPrefixed(std::ostringstream& out, std::string_view prefix,
                           std::string_view lines) {
  size_t start = 0;
  while (start < lines.size()) {
    const size_t end = std::min(lines.find('\n', start), lines.size());
    AppendLine(out, std::string(prefix) + std::string(lines.substr(start, end - start)));
    start = end + 1;
  }
}

}  // namespace navgraph::base
