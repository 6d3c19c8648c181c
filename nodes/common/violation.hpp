#pragma once

// The one format of the algorithm libraries' Validate messages (Ceres's IsValid style):
// "<field> = <value>. Violated constraint: <constraint>", one per line.

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string_view>
#include <type_traits>

namespace navgraph {

// Appends "<field> = <value>. Violated constraint: <constraint>" on its own line.
template <typename T>
void AddViolation(std::ostringstream& out, std::string_view field, const T& value,
                  std::string_view constraint) {
  if (out.tellp() > 0) out << '\n';
  out << field << " = ";
  if constexpr (std::is_floating_point_v<T>) {
    if (std::isnan(value)) {
      out << "nan";  // not "-nan", whatever the sign bit
    } else {
      out << value;
    }
  } else {
    out << value;
  }
  out << ". Violated constraint: " << constraint;
}

// Appends the lines of a nested config's Validate message, each prefixed with the nested
// field's path ("icp." + "max_iterations = 0. ..."), so that a message names the full path.
inline void AppendPrefixed(std::ostringstream& out, std::string_view prefix,
                           std::string_view lines) {
  size_t start = 0;
  while (start < lines.size()) {
    const size_t end = std::min(lines.find('\n', start), lines.size());
    if (out.tellp() > 0) out << '\n';
    out << prefix << lines.substr(start, end - start);
    start = end + 1;
  }
}

}  // namespace navgraph
