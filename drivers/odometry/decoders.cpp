#include "odometry/decoders.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <numbers>

#include "navgraph/base/violation.hpp"

namespace navgraph::odometry {
namespace {

std::string BackwardsMessage(int64_t stamp_us, int64_t previous_us, uint64_t previous_line) {
  return "stamp " + std::to_string(stamp_us) + " us is not after " + std::to_string(previous_us) +
         " us of line " + std::to_string(previous_line) + " (time going backwards)";
}

uint64_t Mask(int bits) { return bits >= 64 ? ~uint64_t{0} : (uint64_t{1} << bits) - 1; }

}  // namespace

int64_t CounterStep(uint64_t previous, uint64_t current, int bits) {
  const uint64_t mask = Mask(bits);
  const uint64_t step = (current - previous) & mask;
  if (bits >= 64) return static_cast<int64_t>(step);
  const uint64_t half = uint64_t{1} << (bits - 1);
  return step >= half ? static_cast<int64_t>(step) - static_cast<int64_t>(uint64_t{1} << bits)
                      : static_cast<int64_t>(step);
}

std::string Validate(const WheelConfig& c) {
  if (!(c.ticks_per_revolution > 0)) {
    return base::Violation("ticks_per_revolution", c.ticks_per_revolution,
                           "ticks_per_revolution > 0");
  }
  if (!(c.wheel_radius_left > 0))
    return base::Violation("wheel_radius_left", c.wheel_radius_left, "> 0");
  if (!(c.wheel_radius_right > 0))
    return base::Violation("wheel_radius_right", c.wheel_radius_right, "> 0");
  if (!(c.track_width > 0)) return base::Violation("track_width", c.track_width, "track_width > 0");
  if (c.counter_bits < 2 || c.counter_bits > 64) {
    return base::Violation("counter_bits", c.counter_bits, "2 <= counter_bits <= 64");
  }
  return "";
}

namespace {

// The common start of both decoders: counts the line, parses it, and returns the Issue
// of a rejected line; a valid line of another type is counted as skipped and leaves
// `parsed.record` empty.
std::optional<Issue> Admit(std::string_view text, uint64_t line_number, bool require_checksum,
                           std::initializer_list<RecordType> types, DecoderStats& stats,
                           RecordOutcome& parsed) {
  ++stats.lines;
  parsed = ParseRecord(text, require_checksum);
  if (!parsed.record) {
    ++stats.rejected;
    return Issue{line_number, std::move(parsed.error)};
  }
  if (std::find(types.begin(), types.end(), parsed.record->type) == types.end()) {
    ++stats.skipped;
    parsed.record.reset();
  }
  return std::nullopt;
}

}  // namespace

WheelDecoder::WheelDecoder(WheelConfig config) : config_(std::move(config)) {}

std::optional<Issue> WheelDecoder::Feed(std::string_view text, uint64_t line_number,
                                        int64_t receive_ns, std::vector<msgs::WheelOdometry>& out) {
  RecordOutcome parsed;
  if (auto rejected = Admit(text, line_number, config_.require_checksum,
                            {RecordType::kOdom, RecordType::kWspd}, stats_, parsed)) {
    return rejected;
  }
  if (!parsed.record) return std::nullopt;  // the other decoder's line
  const Record& r = *parsed.record;
  if (r.type == RecordType::kOdom) {
    const int bits = config_.counter_bits;
    // A raw value must fit the counter, as unsigned or as two's complement.
    const auto fits = [bits](int64_t v) {
      if (bits >= 64) return true;
      const int64_t lo = -(int64_t{1} << (bits - 1));
      const int64_t hi = static_cast<int64_t>(Mask(bits));
      return v >= lo && v <= hi;
    };
    if (!fits(r.left_ticks) || !fits(r.right_ticks)) {
      ++stats_.rejected;
      return Issue{line_number, "ODOM ticks " + std::to_string(r.left_ticks) + "," +
                                    std::to_string(r.right_ticks) + " do not fit a " +
                                    std::to_string(bits) + "-bit counter"};
    }
  }
  std::optional<Issue> issue;
  const bool backwards = last_stamp_us_ && r.stamp_us <= *last_stamp_us_;
  if (backwards) {
    ++stats_.rejected;
    ++stats_.time_backwards;
    issue = Issue{line_number, BackwardsMessage(r.stamp_us, *last_stamp_us_, last_line_)};
  }

  msgs::WheelOdometry odom;
  if (r.type == RecordType::kOdom) {
    const int bits = config_.counter_bits;
    const auto raw_l = static_cast<uint64_t>(r.left_ticks);
    const auto raw_r = static_cast<uint64_t>(r.right_ticks);
    int64_t step_l = 0;
    int64_t step_r = 0;
    if (!have_ticks_) {
      left_count_ = r.left_ticks;
      right_count_ = r.right_ticks;
      have_ticks_ = true;
    } else {
      step_l = CounterStep(last_raw_left_, raw_l, bits);
      step_r = CounterStep(last_raw_right_, raw_r, bits);
      left_count_ += step_l;
      right_count_ += step_r;
    }
    if (last_tick_stamp_us_ && !backwards) {
      const double dt = static_cast<double>(r.stamp_us - *last_tick_stamp_us_) * 1e-6;
      const double per_tick = 2.0 * std::numbers::pi / config_.ticks_per_revolution;
      odom.left_speed = static_cast<double>(step_l) * per_tick * config_.wheel_radius_left / dt;
      odom.right_speed = static_cast<double>(step_r) * per_tick * config_.wheel_radius_right / dt;
    }
    last_raw_left_ = raw_l;
    last_raw_right_ = raw_r;
    last_tick_stamp_us_ = r.stamp_us;
  } else {
    odom.left_speed = r.left_mps;
    odom.right_speed = r.right_mps;
  }
  last_stamp_us_ = r.stamp_us;
  last_line_ = line_number;
  if (backwards) return issue;

  odom.left_ticks = left_count_;
  odom.right_ticks = right_count_;
  odom.header.stamp_ns = config_.stamp == StampSource::kSensor ? r.stamp_us * 1000 : receive_ns;
  odom.header.frame_id = config_.frame_id;
  odom.header.seq = seq_++;
  ++stats_.samples;
  out.push_back(std::move(odom));
  return std::nullopt;
}

ImuDecoder::ImuDecoder(ImuConfig config) : config_(std::move(config)) {}

std::optional<Issue> ImuDecoder::Feed(std::string_view text, uint64_t line_number,
                                      int64_t receive_ns, std::vector<msgs::Imu>& out) {
  RecordOutcome parsed;
  if (auto rejected = Admit(text, line_number, config_.require_checksum,
                            {RecordType::kGyro, RecordType::kImu}, stats_, parsed)) {
    return rejected;
  }
  if (!parsed.record) return std::nullopt;  // the other decoder's line
  const Record& r = *parsed.record;
  if (last_stamp_us_ && r.stamp_us <= *last_stamp_us_) {
    ++stats_.rejected;
    ++stats_.time_backwards;
    Issue issue{line_number, BackwardsMessage(r.stamp_us, *last_stamp_us_, last_line_)};
    last_stamp_us_ = r.stamp_us;
    last_line_ = line_number;
    return issue;
  }
  last_stamp_us_ = r.stamp_us;
  last_line_ = line_number;
  msgs::Imu imu;
  imu.angular_velocity = r.angular_velocity;
  imu.linear_acceleration = r.linear_acceleration;
  if (r.orientation) {
    imu.orientation = *r.orientation;
    imu.has_orientation = true;
  }
  imu.header.stamp_ns = config_.stamp == StampSource::kSensor ? r.stamp_us * 1000 : receive_ns;
  imu.header.frame_id = config_.frame_id;
  imu.header.seq = seq_++;
  ++stats_.samples;
  out.push_back(std::move(imu));
  return std::nullopt;
}

}  // namespace navgraph::odometry
