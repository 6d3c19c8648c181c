#pragma once

// The navgraph line protocol of the wheel-encoder and gyro/IMU boards. There is no
// standard one, so it is shaped like NMEA 0183: printable ASCII, one record per line,
// comma-separated, a "$" and a type first, the sensor's own timestamp second, and an
// optional "*hh" checksum (XOR of the bytes between "$" and "*", two hex digits):
//
//   $ODOM,<stamp_us>,<left_ticks>,<right_ticks>[*hh]   raw encoder counters
//   $WSPD,<stamp_us>,<left_mps>,<right_mps>[*hh]       wheel speeds [m/s]
//   $GYRO,<stamp_us>,<wz>[*hh]                         yaw rate [rad/s]
//   $IMU,<stamp_us>,<wx>,<wy>,<wz>,<ax>,<ay>,<az>[,<qw>,<qx>,<qy>,<qz>][*hh]
//                                                      rates [rad/s], specific force
//                                                      [m/s^2], optional unit quaternion
//
// stamp_us: microseconds of the board's clock, a non-negative integer. Ticks: decimal
// integers, the raw counter value (a counter of N bits, see WheelConfig::counter_bits;
// negative values are accepted for signed counters). Speeds and rates: decimal numbers,
// sensor frame (x forward, y left, z up; positive wz turns left). Example:
//
//   $ODOM,1700000000,1024,-2048*07
//
// The full grammar, with errors, is in docs/formats.md.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace navgraph::odometry {

enum class RecordType { kOdom, kWspd, kGyro, kImu };

struct Record {
  RecordType type = RecordType::kOdom;
  int64_t stamp_us = 0;
  int64_t left_ticks = 0;  // kOdom
  int64_t right_ticks = 0;
  double left_mps = 0;  // kWspd
  double right_mps = 0;
  std::array<double, 3> angular_velocity{};          // kGyro (z only), kImu [rad/s]
  std::array<double, 3> linear_acceleration{};       // kImu [m/s^2]
  std::optional<std::array<double, 4>> orientation;  // kImu, w x y z
};

struct RecordOutcome {
  std::optional<Record> record;
  std::string error;  // without the line number: the caller knows it
};

// Parses one line (terminator removed). A checksum, when present, must match; without
// one the line is accepted unless require_checksum.
RecordOutcome ParseRecord(std::string_view line, bool require_checksum = false);

const char* RecordTypeName(RecordType type);  // "ODOM", "WSPD", "GYRO", "IMU"

// The line for a record, with its checksum; what a board (or the simulator) sends.
std::string FormatRecord(const Record& record);

}  // namespace navgraph::odometry
