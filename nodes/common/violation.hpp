#pragma once

// The one format of the algorithm libraries' Validate messages (Ceres's IsValid style):
// "<field> = <value>. Violated constraint: <constraint>", one per line.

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

}  // namespace navgraph
