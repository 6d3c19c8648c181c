#include "odometry/protocol.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <vector>

#include "stream/checked_line.hpp"

namespace navgraph::odometry {
namespace {

struct Reject {
  std::string message;
};

std::string FieldError(std::string_view type, size_t i, std::string_view name,
                       std::string_view value, std::string_view why) {
  return std::string(type) + " field " + std::to_string(i) + " (" + std::string(name) + ") '" +
         std::string(value) + "': " + std::string(why);
}

int64_t Integer(std::string_view type, const std::vector<std::string_view>& f, size_t i,
                std::string_view name) {
  const std::string_view s = f[i];
  int64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) {
    throw Reject{FieldError(type, i, name, s, s.empty() ? "empty" : "not an integer")};
  }
  return v;
}

double Number(std::string_view type, const std::vector<std::string_view>& f, size_t i,
              std::string_view name) {
  const std::string_view s = f[i];
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) {
    throw Reject{FieldError(type, i, name, s, s.empty() ? "empty" : "not a finite number")};
  }
  return v;
}

void ExpectCount(std::string_view type, const std::vector<std::string_view>& f, size_t a,
                 size_t b = 0) {
  const size_t n = f.size() - 1;
  if (n == a || (b != 0 && n == b)) return;
  throw Reject{std::string(type) + " has " + std::to_string(n) + " fields, expected " +
               std::to_string(a) + (b != 0 ? " or " + std::to_string(b) : "")};
}

}  // namespace

const char* RecordTypeName(RecordType t) {
  switch (t) {
    case RecordType::kOdom:
      return "ODOM";
    case RecordType::kWspd:
      return "WSPD";
    case RecordType::kGyro:
      return "GYRO";
    case RecordType::kImu:
      return "IMU";
  }
  return "";
}

RecordOutcome ParseRecord(std::string_view line, bool require_checksum) {
  RecordOutcome out;
  try {
    const stream::Unwrapped framed =
        stream::UnwrapChecked(line, require_checksum, "a record", "line");
    if (!framed.ok()) throw Reject{framed.error};
    const std::string_view body = framed.body;
    const std::vector<std::string_view> f = stream::SplitFields(body);
    const std::string_view type = f[0];
    Record r;
    if (type == "ODOM") {
      r.type = RecordType::kOdom;
      ExpectCount(type, f, 3);
    } else if (type == "WSPD") {
      r.type = RecordType::kWspd;
      ExpectCount(type, f, 3);
    } else if (type == "GYRO") {
      r.type = RecordType::kGyro;
      ExpectCount(type, f, 2);
    } else if (type == "IMU") {
      r.type = RecordType::kImu;
      ExpectCount(type, f, 7, 11);
    } else {
      throw Reject{"unknown record type '" + std::string(type) +
                   "' (expected ODOM, WSPD, GYRO or IMU)"};
    }
    r.stamp_us = Integer(type, f, 1, "stamp_us");
    if (r.stamp_us < 0) throw Reject{FieldError(type, 1, "stamp_us", f[1], "negative")};
    // Stamps become int64 nanoseconds.
    if (r.stamp_us > INT64_MAX / 1000)
      throw Reject{FieldError(type, 1, "stamp_us", f[1], "too large")};
    switch (r.type) {
      case RecordType::kOdom:
        r.left_ticks = Integer(type, f, 2, "left_ticks");
        r.right_ticks = Integer(type, f, 3, "right_ticks");
        break;
      case RecordType::kWspd:
        r.left_mps = Number(type, f, 2, "left_mps");
        r.right_mps = Number(type, f, 3, "right_mps");
        break;
      case RecordType::kGyro:
        r.angular_velocity[2] = Number(type, f, 2, "wz");
        break;
      case RecordType::kImu: {
        static constexpr const char* kNames[] = {"wx", "wy", "wz", "ax", "ay",
                                                 "az", "qw", "qx", "qy", "qz"};
        for (size_t k = 0; k < 3; ++k) r.angular_velocity[k] = Number(type, f, 2 + k, kNames[k]);
        for (size_t k = 0; k < 3; ++k) {
          r.linear_acceleration[k] = Number(type, f, 5 + k, kNames[3 + k]);
        }
        if (f.size() == 12) {
          std::array<double, 4> q{};
          for (size_t k = 0; k < 4; ++k) q[k] = Number(type, f, 8 + k, kNames[6 + k]);
          const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
          // A board's float quaternion is normalised to ~1e-6; 1e-3 catches wrong fields.
          if (std::abs(norm - 1.0) > 1e-3) {
            char what[96];
            std::snprintf(what, sizeof what, "IMU orientation has norm %.6f, expected 1", norm);
            throw Reject{what};
          }
          r.orientation = q;
        }
        break;
      }
    }
    out.record = r;
  } catch (const Reject& r) {
    out.error = r.message;
  }
  return out;
}

std::string FormatRecord(const Record& r) {
  char buf[512];
  const long long stamp = r.stamp_us;
  switch (r.type) {
    case RecordType::kOdom:
      std::snprintf(buf, sizeof buf, "ODOM,%lld,%lld,%lld", stamp,
                    static_cast<long long>(r.left_ticks), static_cast<long long>(r.right_ticks));
      break;
    case RecordType::kWspd:
      std::snprintf(buf, sizeof buf, "WSPD,%lld,%.17g,%.17g", stamp, r.left_mps, r.right_mps);
      break;
    case RecordType::kGyro:
      std::snprintf(buf, sizeof buf, "GYRO,%lld,%.17g", stamp, r.angular_velocity[2]);
      break;
    case RecordType::kImu: {
      const auto& w = r.angular_velocity;
      const auto& a = r.linear_acceleration;
      int n = std::snprintf(buf, sizeof buf, "IMU,%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", stamp,
                            w[0], w[1], w[2], a[0], a[1], a[2]);
      if (r.orientation) {
        const auto& q = *r.orientation;
        std::snprintf(buf + n, sizeof buf - n, ",%.17g,%.17g,%.17g,%.17g", q[0], q[1], q[2], q[3]);
      }
      break;
    }
  }
  char sum[4];
  std::snprintf(sum, sizeof sum, "%02X", stream::XorChecksum(buf));
  return std::string("$") + buf + "*" + sum;
}

}  // namespace navgraph::odometry
