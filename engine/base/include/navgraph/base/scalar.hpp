#pragma once

// The one grammar of scalars in navgraph's text files: graph files (the engine's loader),
// scenarios, and every YAML document read through navgraph/base/yaml_reader.hpp. A value
// means the same wherever it is written.

#include <cstdint>
#include <optional>
#include <string_view>

namespace navgraph::base {

// true/yes/on and false/no/off (YAML 1.1's words, as ROS files use them).
std::optional<bool> ParseBool(std::string_view text);

// A finite decimal number as std::from_chars reads it ("1", "-2.5", "1e-3", ".5"), with an
// optional leading '+'; no spaces, no hexadecimal, no inf or nan.
std::optional<double> ParseNumber(std::string_view text);

// A decimal integer ("42", "-7", "+3") that fits in 64 bits; "5.0" and "1e3" are not.
std::optional<int64_t> ParseInteger(std::string_view text);

}  // namespace navgraph::base
