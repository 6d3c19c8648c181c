#pragma once

// The line framing of NMEA 0183, which our odometry/IMU protocol borrows: printable
// ASCII, a leading '$', comma-separated fields, and an optional "*hh" checksum (the XOR
// of the bytes between '$' and '*', two hex digits). Shared by drivers/nmea and
// drivers/odometry.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace navgraph::stream {

// XOR of the bytes: the NMEA 0183 checksum.
uint8_t XorChecksum(std::string_view body);

struct Unwrapped {
  std::string_view body;  // between '$' and '*' (or the end), into the line
  bool had_checksum = false;
  std::string error;  // "" when the line is well framed
  bool ok() const { return error.empty(); }
};

// Checks the framing of `line` (no line terminator). `what` names a line in the error
// for a missing '$' ("an NMEA sentence"), `noun` in the checksum error ("sentence"), e.g.
// "bad checksum: the sentence says 4A, its bytes give 47".
Unwrapped UnwrapChecked(std::string_view line, bool require_checksum, std::string_view what,
                        std::string_view noun);

// The comma-separated fields of a body; empty fields are kept ("a,,b" has three).
std::vector<std::string_view> SplitFields(std::string_view body);

}  // namespace navgraph::stream
