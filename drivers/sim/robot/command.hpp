#pragma once

// The command line protocol of a planner driving the robot, framed like the other navgraph
// line protocols (docs/formats.md, "Line protocols"; drivers/odometry/protocol.hpp):
//
//   $CMD,<stamp_us>,<speed>,<curvature>[*hh]
//
// stamp_us: microseconds of the planner's clock, a non-negative integer; speed [m/s] and
// curvature [1/m] (positive turns left): finite decimal numbers. The checksum is the NMEA
// one (XOR of the bytes between "$" and "*", two hex digits), optional unless required;
// when present it must match. Example: "$CMD,1500000,1.2,-0.05*hh".

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "sim/robot/robot.hpp"

namespace navgraph::sim {

struct StampedCommand {
  int64_t stamp_us = 0;  // [µs] of the planner's clock
  Command command;
};

// The line for a command with its checksum and "\r\n". Throws std::invalid_argument for
// a negative stamp or a non-finite speed or curvature.
std::string FormatCommand(const StampedCommand& command);

// Parses one line (a trailing "\r\n" or "\n" is allowed). On an error returns nullopt and,
// when `error` is given, the reason (e.g. "CMD field 2 (speed) 'fast': not a finite
// number").
std::optional<StampedCommand> ParseCommand(std::string_view line, std::string* error,
                                           bool require_checksum = false);

}  // namespace navgraph::sim
