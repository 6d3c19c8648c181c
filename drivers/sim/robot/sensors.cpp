#include "sim/robot/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/angle.hpp"
#include "navgraph/base/violation.hpp"
#include "stream/checked_line.hpp"

namespace navgraph::sim {
namespace {

constexpr double kPi = std::numbers::pi;

bool Positive(double v) { return v > 0 && std::isfinite(v); }
bool NonNegative(double v) { return v >= 0 && std::isfinite(v); }

template <typename Config>
void Check(const Config& config, const char* what) {
  if (const std::string error = Validate(config); !error.empty()) {
    throw std::invalid_argument(std::string(what) + ": " + error);
  }
}

// "$" body "*hh\r\n": the NMEA 0183 framing our line protocols share (stream/checked_line).
std::string Framed(const std::string& body) {
  char sum[4];
  std::snprintf(sum, sizeof sum, "%02X", stream::XorChecksum(body));
  return "$" + body + "*" + sum + "\r\n";
}

int64_t StampUs(int64_t stamp_ns, const char* who) {
  if (stamp_ns < 0) {
    throw std::invalid_argument(std::string(who) + ": stamp_ns = " + std::to_string(stamp_ns) +
                                " is negative (the protocol's stamps are >= 0)");
  }
  return stamp_ns / 1000;
}

uint64_t CounterMask(int bits) { return bits >= 64 ? ~uint64_t{0} : (uint64_t{1} << bits) - 1; }

// One Gauss–Markov step of a unit-variance process over dt [s] with time constant tau.
double GaussMarkov(double x, double dt, double tau, double w) {
  const double phi = std::exp(-dt / tau);
  return phi * x + std::sqrt(std::max(0.0, 1.0 - phi * phi)) * w;
}

// Civil date of days since 1970-01-01 (H. Hinnant's civil_from_days).
void CivilFromDays(int64_t z, int& year, unsigned& month, unsigned& day) {
  z += 719468;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const auto doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  day = doy - (153 * mp + 2) / 5 + 1;
  month = mp < 10 ? mp + 3 : mp - 9;
  year = static_cast<int>(yoe + era * 400 + (month <= 2 ? 1 : 0));
}

// (d)ddmm.mmmmmmm and its hemisphere letter.
std::string Angle(double degrees, int degree_digits, char positive, char negative) {
  const double a = std::abs(degrees);
  const auto units = static_cast<int64_t>(std::llround(a * 60.0 * 1e7));  // 1e-7 minutes
  const int64_t deg = units / (60 * 10000000LL);
  const int64_t rest = units - deg * 60 * 10000000LL;
  char text[40];
  std::snprintf(text, sizeof text, "%0*lld%02lld.%07lld,%c", degree_digits,
                static_cast<long long>(deg), static_cast<long long>(rest / 10000000LL),
                static_cast<long long>(rest % 10000000LL), degrees < 0 ? negative : positive);
  return text;
}

std::string Join(const std::vector<std::string>& fields) {
  std::string out;
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) out += ',';
    out += fields[i];
  }
  return out;
}

std::string Printf(const char* format, double v) {
  char text[48];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// WheelEncoderSim

std::string Validate(const WheelEncoderConfig& c) {
  if (!Positive(c.ticks_per_revolution)) {
    return base::Violation("ticks_per_revolution", c.ticks_per_revolution,
                           "ticks_per_revolution > 0");
  }
  if (!Positive(c.wheel_radius)) return base::Violation("wheel_radius", c.wheel_radius, "> 0");
  if (!Positive(c.track_width)) return base::Violation("track_width", c.track_width, "> 0");
  if (!(c.scale_error_left > -0.5 && c.scale_error_left < 0.5)) {
    return base::Violation("scale_error_left", c.scale_error_left, "-0.5 < scale_error_left < 0.5");
  }
  if (!(c.scale_error_right > -0.5 && c.scale_error_right < 0.5)) {
    return base::Violation("scale_error_right", c.scale_error_right,
                           "-0.5 < scale_error_right < 0.5");
  }
  if (!(c.slip_sigma >= 0 && c.slip_sigma <= 0.5)) {
    return base::Violation("slip_sigma", c.slip_sigma, "0 <= slip_sigma <= 0.5");
  }
  if (c.counter_bits < 2 || c.counter_bits > 64) {
    return base::Violation("counter_bits", c.counter_bits, "2 <= counter_bits <= 64");
  }
  const uint64_t mask = CounterMask(c.counter_bits);
  if (c.initial_left > mask) {
    return base::Violation("initial_left", static_cast<double>(c.initial_left),
                           "initial_left < 2^counter_bits");
  }
  if (c.initial_right > mask) {
    return base::Violation("initial_right", static_cast<double>(c.initial_right),
                           "initial_right < 2^counter_bits");
  }
  return "";
}

WheelEncoderSim::WheelEncoderSim(const Config& config) : config_(config), random_(config.seed) {
  Check(config_, "WheelEncoderConfig");
}

std::string WheelEncoderSim::Sample(const RobotState& prev, const RobotState& now,
                                    int64_t stamp_ns) {
  const int64_t stamp_us = StampUs(stamp_ns, "WheelEncoderSim::Sample");
  // The ground each wheel rolled over: s ∓ Δθ b/2.
  const double s = now.distance - prev.distance;
  const double turn = base::WrapAngle(now.theta - prev.theta);
  const double half = 0.5 * config_.track_width * turn;
  const double ground[2] = {s - half, s + half};
  const double scale[2] = {config_.scale_error_left, config_.scale_error_right};
  double* fraction[2] = {&left_fraction_, &right_fraction_};
  int64_t* count[2] = {&left_count_, &right_count_};
  for (int w = 0; w < 2; ++w) {
    const double slip = std::min(std::abs(config_.slip_sigma * random_.Normal()), 0.5);
    const double radius = config_.wheel_radius * (1.0 + scale[w]);
    const double turns = ground[w] / (radius * (1.0 - slip)) / (2.0 * kPi);
    *fraction[w] += turns * config_.ticks_per_revolution;
    const double whole = std::floor(*fraction[w]);
    *fraction[w] -= whole;
    *count[w] += static_cast<int64_t>(whole);
  }
  const uint64_t mask = CounterMask(config_.counter_bits);
  const uint64_t raw_left = (config_.initial_left + static_cast<uint64_t>(left_count_)) & mask;
  const uint64_t raw_right = (config_.initial_right + static_cast<uint64_t>(right_count_)) & mask;
  char body[96];
  std::snprintf(body, sizeof body, "ODOM,%lld,%llu,%llu", static_cast<long long>(stamp_us),
                static_cast<unsigned long long>(raw_left),
                static_cast<unsigned long long>(raw_right));
  return Framed(body);
}

// ---------------------------------------------------------------------------------------
// GyroSim

std::string Validate(const GyroConfig& c) {
  if (!std::isfinite(c.bias)) return base::Violation("bias", c.bias, "finite");
  if (!NonNegative(c.bias_walk_sigma)) {
    return base::Violation("bias_walk_sigma", c.bias_walk_sigma, "bias_walk_sigma >= 0");
  }
  if (!NonNegative(c.noise_sigma)) return base::Violation("noise_sigma", c.noise_sigma, ">= 0");
  if (!(c.scale_error > -0.5 && c.scale_error < 0.5)) {
    return base::Violation("scale_error", c.scale_error, "-0.5 < scale_error < 0.5");
  }
  return "";
}

GyroSim::GyroSim(const Config& config) : config_(config), random_(config.seed), bias_(config.bias) {
  Check(config_, "GyroConfig");
}

std::string GyroSim::Sample(const RobotState& truth, int64_t stamp_ns) {
  const int64_t stamp_us = StampUs(stamp_ns, "GyroSim::Sample");
  const double walk = random_.Normal();
  const double noise = random_.Normal();
  if (last_stamp_ns_ && stamp_ns > *last_stamp_ns_) {
    const double dt = static_cast<double>(stamp_ns - *last_stamp_ns_) * 1e-9;
    bias_ += config_.bias_walk_sigma * std::sqrt(dt) * walk;
  }
  last_stamp_ns_ = stamp_ns;
  const double rate = truth.speed * truth.curvature;
  const double measured = (1.0 + config_.scale_error) * rate + bias_ + config_.noise_sigma * noise;
  char body[64];
  std::snprintf(body, sizeof body, "GYRO,%lld,%.7f", static_cast<long long>(stamp_us), measured);
  return Framed(body);
}

// ---------------------------------------------------------------------------------------
// GnssSim

std::string Validate(const GnssConfig& c) {
  const auto upper = [](char ch) { return ch >= 'A' && ch <= 'Z'; };
  if (c.talker.size() != 2 || !upper(c.talker[0]) || !upper(c.talker[1])) {
    return base::Violation("talker", "'" + c.talker + "'", "two upper-case letters");
  }
  if (!(c.rate_hz >= 1 && c.rate_hz <= 10)) {
    return base::Violation("rate_hz", c.rate_hz, "1 <= rate_hz <= 10");
  }
  if (!NonNegative(c.horizontal_sigma)) {
    return base::Violation("horizontal_sigma", c.horizontal_sigma, "horizontal_sigma >= 0");
  }
  if (!NonNegative(c.vertical_sigma)) {
    return base::Violation("vertical_sigma", c.vertical_sigma, "vertical_sigma >= 0");
  }
  if (!(c.correlated_share >= 0 && c.correlated_share <= 1)) {
    return base::Violation("correlated_share", c.correlated_share, "0 <= correlated_share <= 1");
  }
  if (!Positive(c.correlation_time)) {
    return base::Violation("correlation_time", c.correlation_time, "correlation_time > 0");
  }
  if (!NonNegative(c.speed_sigma)) return base::Violation("speed_sigma", c.speed_sigma, ">= 0");
  if (c.satellites_open_sky < 4 || c.satellites_open_sky > 99) {
    return base::Violation("satellites_open_sky", c.satellites_open_sky,
                           "4 <= satellites_open_sky <= 99");
  }
  if (!(c.hdop_open_sky > 0 && c.hdop_open_sky < 50)) {
    return base::Violation("hdop_open_sky", c.hdop_open_sky, "0 < hdop_open_sky < 50");
  }
  if (!NonNegative(c.multipath_sigma)) {
    return base::Violation("multipath_sigma", c.multipath_sigma, "multipath_sigma >= 0");
  }
  if (!Positive(c.multipath_time)) {
    return base::Violation("multipath_time", c.multipath_time, "multipath_time > 0");
  }
  if (!(c.no_fix_blocked >= 0 && c.no_fix_blocked < 1)) {
    return base::Violation("no_fix_blocked", c.no_fix_blocked, "0 <= no_fix_blocked < 1");
  }
  if (!std::isfinite(c.geoid_separation)) {
    return base::Violation("geoid_separation", c.geoid_separation, "finite");
  }
  return "";
}

GnssSim::GnssSim(const Config& config) : config_(config), random_(config.seed) {
  Check(config_, "GnssConfig");
}

int64_t GnssSim::period_ns() const { return std::llround(1e9 / config_.rate_hz); }

std::vector<std::string> GnssSim::Sample(double latitude, double longitude, double altitude,
                                         double speed, double course_deg, int64_t utc_stamp_ns,
                                         double sky_blocked) {
  if (utc_stamp_ns < 0) {
    throw std::invalid_argument("GnssSim::Sample: utc_stamp_ns = " + std::to_string(utc_stamp_ns) +
                                " is before 1970");
  }
  if (!std::isfinite(latitude) || !std::isfinite(longitude) || !std::isfinite(altitude) ||
      std::abs(latitude) > 90) {
    throw std::invalid_argument("GnssSim::Sample: the true position is not finite or |lat| > 90");
  }
  const double b = std::isnan(sky_blocked) ? 1.0 : std::clamp(sky_blocked, 0.0, 1.0);

  // The same random draws on every call, fix or not, so a run's errors do not depend on
  // where the sky was blocked.
  double w[10];
  for (double& x : w) x = random_.Normal();
  const double jitter = random_.Uniform();

  if (!last_stamp_ns_) {
    slow_ = Eigen::Vector3d(w[0], w[1], w[2]);  // the stationary distribution
    multipath_ = Eigen::Vector2d(w[3], w[4]);
  } else {
    const double dt = std::max(0.0, static_cast<double>(utc_stamp_ns - *last_stamp_ns_) * 1e-9);
    for (int i = 0; i < 3; ++i)
      slow_[i] = GaussMarkov(slow_[i], dt, config_.correlation_time, w[i]);
    for (int i = 0; i < 2; ++i) {
      multipath_[i] = GaussMarkov(multipath_[i], dt, config_.multipath_time, w[3 + i]);
    }
  }
  last_stamp_ns_ = utc_stamp_ns;

  // Urban canyon: fewer satellites, a larger HDOP and every error with it.
  const double open = 1.0 - b;
  int satellites = static_cast<int>(std::lround(config_.satellites_open_sky * open)) +
                   static_cast<int>(std::floor(jitter * 3.0)) - 1;
  satellites = std::clamp(satellites, 0, config_.satellites_open_sky);
  const double hdop = open > 0 ? std::min(99.9, config_.hdop_open_sky / std::pow(open, 1.5)) : 99.9;
  const bool fix = b <= config_.no_fix_blocked && satellites >= 4;
  const double grow = hdop / config_.hdop_open_sky;
  const double slow = std::sqrt(config_.correlated_share);
  const double white = std::sqrt(1.0 - config_.correlated_share);
  const double sh = config_.horizontal_sigma * grow;
  const double sv = config_.vertical_sigma * grow;
  const double mp = config_.multipath_sigma * b;
  const double east = sh * (slow * slow_[0] + white * w[5]) + mp * multipath_[0];
  const double north = sh * (slow * slow_[1] + white * w[6]) + mp * multipath_[1];
  const double up = sv * (slow * slow_[2] + white * w[7]);

  // Metres to degrees on the WGS84 ellipsoid (radii of curvature in the meridian, M, and
  // in the prime vertical, N).
  constexpr double kA = 6378137.0;
  constexpr double kE2 = 6.69437999014e-3;
  const double phi = latitude * kPi / 180.0;
  const double sin_phi = std::sin(phi);
  const double den = 1.0 - kE2 * sin_phi * sin_phi;
  const double m_radius = kA * (1.0 - kE2) / (den * std::sqrt(den));
  const double n_radius = kA / std::sqrt(den);
  const double lat = std::clamp(latitude + north / m_radius * 180.0 / kPi, -90.0, 90.0);
  double lon = longitude + east / (n_radius * std::max(std::cos(phi), 1e-9)) * 180.0 / kPi;
  lon = std::remainder(lon, 360.0);
  const double alt = altitude + up;

  // Velocity with white noise per axis.
  const double course = course_deg * kPi / 180.0;
  const double ve = speed * std::sin(course) + config_.speed_sigma * w[8];
  const double vn = speed * std::cos(course) + config_.speed_sigma * w[9];
  const double sog = std::hypot(ve, vn);
  double cog = std::atan2(ve, vn) * 180.0 / kPi;
  if (cog < 0) cog += 360.0;

  // UTC time of day and date.
  constexpr int64_t kDayNs = 86400LL * 1000000000LL;
  const int64_t days = utc_stamp_ns / kDayNs;
  const int64_t centis = (utc_stamp_ns - days * kDayNs) / 10000000LL;
  char time[32];
  std::snprintf(time, sizeof time, "%02lld%02lld%02lld.%02lld",
                static_cast<long long>(centis / 360000), static_cast<long long>(centis / 6000 % 60),
                static_cast<long long>(centis / 100 % 60), static_cast<long long>(centis % 100));
  int year = 0;
  unsigned month = 0;
  unsigned day = 0;
  CivilFromDays(days, year, month, day);
  char date[32];
  std::snprintf(date, sizeof date, "%02u%02u%02d", day, month, year % 100);
  char sats[16];
  std::snprintf(sats, sizeof sats, "%02d", satellites);

  std::vector<std::string> gga = {config_.talker + "GGA", time};
  std::vector<std::string> rmc = {config_.talker + "RMC", time, fix ? "A" : "V"};
  if (fix) {
    const std::string lat_text = Angle(lat, 2, 'N', 'S');
    const std::string lon_text = Angle(lon, 3, 'E', 'W');
    gga.insert(gga.end(), {lat_text, lon_text, "1", sats, Printf("%.1f", hdop),
                           Printf("%.3f", alt - config_.geoid_separation), "M",
                           Printf("%.3f", config_.geoid_separation), "M", "", ""});
    rmc.insert(rmc.end(), {lat_text, lon_text, Printf("%.3f", sog / (1852.0 / 3600.0)),
                           Printf("%.2f", cog), date, "", "", "A"});
  } else {
    // No fix: the position fields empty ("," is two empty fields, value and hemisphere).
    gga.insert(gga.end(), {",", ",", "0", sats, "99.99", "", "", "", "", "", ""});
    rmc.insert(rmc.end(), {",", ",", "", "", date, "", "", "N"});
  }
  return {Framed(Join(gga)), Framed(Join(rmc))};
}

// ---------------------------------------------------------------------------------------
// SkyBlocked

std::string Validate(const SkyConfig& c) {
  if (c.azimuth_rays < 4 || c.azimuth_rays > 100000) {
    return base::Violation("azimuth_rays", c.azimuth_rays, "4 <= azimuth_rays <= 100000");
  }
  if (!(c.elevation_mask_deg >= 0 && c.elevation_mask_deg < 90)) {
    return base::Violation("elevation_mask_deg", c.elevation_mask_deg,
                           "0 <= elevation_mask_deg < 90");
  }
  if (!Positive(c.max_range)) return base::Violation("max_range", c.max_range, "max_range > 0");
  return "";
}

double SkyBlocked(const WorldDescription& world, const Eigen::Vector2d& position,
                  double antenna_height, const SkyConfig& config) {
  Check(config, "SkyConfig");
  if (!position.allFinite() || !std::isfinite(antenna_height)) {
    throw std::invalid_argument("SkyBlocked: the position or antenna height is not finite");
  }
  const int n = config.azimuth_rays;
  const double step = 2.0 * kPi / n;
  const double sin_mask = std::sin(config.elevation_mask_deg * kPi / 180.0);
  const double tan_mask = std::tan(config.elevation_mask_deg * kPi / 180.0);
  const double range = config.max_range;
  std::vector<double> top(static_cast<size_t>(n), tan_mask);  // tan of the highest elevation
  std::vector<Eigen::Vector2d> directions(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    directions[static_cast<size_t>(k)] = {std::cos(k * step), std::sin(k * step)};
  }

  const auto wall = [&](const Eigen::Vector2d& a_world, const Eigen::Vector2d& b_world, double h) {
    const Eigen::Vector2d a = a_world - position;
    const Eigen::Vector2d b = b_world - position;
    // Cheap rejection first, then the exact distance of the edge.
    if ((a.x() > range && b.x() > range) || (a.x() < -range && b.x() < -range) ||
        (a.y() > range && b.y() > range) || (a.y() < -range && b.y() < -range)) {
      return;
    }
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    if (len2 <= 0) return;
    const double t = std::clamp(-a.dot(ab) / len2, 0.0, 1.0);
    const double nearest = (a + t * ab).norm();
    if (nearest > range || h <= tan_mask * nearest) return;  // out of range or below the mask
    const double cross = a.x() * b.y() - a.y() * b.x();
    if (std::abs(cross) <= 1e-12 * len2) return;  // seen edge-on
    // The azimuths the edge spans, counter-clockwise from `start` (less than π).
    const double angle_a = std::atan2(a.y(), a.x());
    const double angle_b = std::atan2(b.y(), b.x());
    double start = cross > 0 ? angle_a : angle_b;
    double span = (cross > 0 ? angle_b : angle_a) - start;
    if (span < 0) span += 2.0 * kPi;
    if (start < 0) start += 2.0 * kPi;
    for (auto k = static_cast<int64_t>(std::ceil(start / step));
         static_cast<double>(k) * step <= start + span; ++k) {
      const Eigen::Vector2d& dir = directions[static_cast<size_t>(k % n)];
      // p + d·dir on the line a + u·ab: d (dir × ab) = a × ab.
      const double den = dir.x() * ab.y() - dir.y() * ab.x();
      if (std::abs(den) < 1e-15) continue;
      const double d = (a.x() * ab.y() - a.y() * ab.x()) / den;
      if (!(d > 0) || d > range) continue;
      double& slot = top[static_cast<size_t>(k % n)];
      slot = std::max(slot, h / d);
    }
  };

  for (const Building& building : world.buildings) {
    const double h = building.height - antenna_height;
    if (!(h > 0)) continue;
    const auto ring = [&](const std::vector<Eigen::Vector2d>& points) {
      for (size_t i = 0; i < points.size(); ++i) {
        wall(points[i], points[(i + 1) % points.size()], h);
      }
    };
    ring(building.footprint.outer);
    for (const auto& hole : building.footprint.holes) ring(hole);
  }

  double sum = 0.0;
  for (double t : top) {
    if (t > tan_mask) sum += (t / std::sqrt(1.0 + t * t) - sin_mask) / (1.0 - sin_mask);
  }
  return sum / n;
}

}  // namespace navgraph::sim
