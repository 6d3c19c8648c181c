#pragma once

// Protocol lines (protocol.hpp) -> msgs::WheelOdometry and msgs::Imu.
//
// Wheels. $ODOM carries raw counters of WheelConfig::counter_bits bits. The decoder
// unwraps them: the step between two samples is taken modulo 2^bits into
// [-2^(bits-1), 2^(bits-1)), so a counter passing its maximum (or zero, backwards)
// continues smoothly, and left_ticks/right_ticks of the message are the unwrapped
// running counts, starting from the first raw value. Speeds are the tick steps over
// the stamp step: v = dticks / ticks_per_revolution * 2 pi r / dt, the mean over the
// interval ending at the sample. The first sample has no interval: speeds 0. $WSPD
// gives the speeds directly (ticks stay at the last $ODOM counts, 0 if none).
//
// IMU. $GYRO fills angular_velocity.z only (x, y and the acceleration are 0); $IMU
// fills both vectors and, with 10 values, the orientation (has_orientation).
//
// Stamps. kSensor: stamp_us x 1000 of the board's clock; kReceive: the host receive
// time. A sample whose sensor stamp is not after the previous one is rejected with an
// Issue naming both stamps; it becomes the new reference (a board that restarted its
// clock resumes at the next sample) and, for $ODOM, its tick step is kept in the counts.
//
// Lines of the other decoder's types (e.g. $GYRO in a wheel stream, for boards that
// send everything on one link) are skipped and counted. Thread-compatible.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "navgraph/msgs/messages.hpp"
#include "odometry/protocol.hpp"

namespace navgraph::odometry {

enum class StampSource { kSensor, kReceive };

struct Issue {
  uint64_t line = 0;  // 1-based line number in the stream
  std::string message;
};

struct WheelConfig {
  double ticks_per_revolution = 4096;  // encoder ticks per wheel revolution (after quadrature)
  double wheel_radius_left = 0.15;     // [m]
  double wheel_radius_right = 0.15;    // [m]
  double track_width = 0.5;            // distance between the wheel contact points [m]
  int counter_bits = 32;               // width of the board's tick counters, 2..64 [bits]
  bool require_checksum = false;       // reject lines without "*hh"
  StampSource stamp = StampSource::kSensor;
  std::string frame_id = "base_link";
};

// A non-empty message names the field, its value and the violated constraint.
std::string Validate(const WheelConfig& config);

struct DecoderStats {
  uint64_t lines = 0;
  uint64_t samples = 0;         // messages emitted
  uint64_t rejected = 0;        // lines rejected with an Issue
  uint64_t time_backwards = 0;  // of which a stamp not after the previous one
  uint64_t skipped = 0;         // valid lines of the other decoder's types
};

class WheelDecoder {
 public:
  explicit WheelDecoder(WheelConfig config = {});
  std::optional<Issue> Feed(std::string_view text, uint64_t line_number, int64_t receive_ns,
                            std::vector<msgs::WheelOdometry>& out);
  const DecoderStats& stats() const { return stats_; }

 private:
  WheelConfig config_;
  DecoderStats stats_;
  bool have_ticks_ = false;
  uint64_t last_raw_left_ = 0;
  uint64_t last_raw_right_ = 0;
  int64_t left_count_ = 0;
  int64_t right_count_ = 0;
  std::optional<int64_t> last_tick_stamp_us_;  // of the last $ODOM
  std::optional<int64_t> last_stamp_us_;       // of the last $ODOM or $WSPD
  uint64_t last_line_ = 0;
  uint64_t seq_ = 0;
};

struct ImuConfig {
  bool require_checksum = false;
  StampSource stamp = StampSource::kSensor;
  std::string frame_id = "imu";
};

class ImuDecoder {
 public:
  explicit ImuDecoder(ImuConfig config = {});
  std::optional<Issue> Feed(std::string_view text, uint64_t line_number, int64_t receive_ns,
                            std::vector<msgs::Imu>& out);
  const DecoderStats& stats() const { return stats_; }

 private:
  ImuConfig config_;
  DecoderStats stats_;
  std::optional<int64_t> last_stamp_us_;
  uint64_t last_line_ = 0;
  uint64_t seq_ = 0;
};

// The signed step from `previous` to `current` of a counter `bits` wide (2..64):
// the representative of (current - previous) mod 2^bits in [-2^(bits-1), 2^(bits-1)).
int64_t CounterStep(uint64_t previous, uint64_t current, int bits);

}  // namespace navgraph::odometry
