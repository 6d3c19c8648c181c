// The sensor sims, read back by the real drivers: $ODOM by odometry::WheelDecoder and dead
// reckoning, $GYRO by odometry::ImuDecoder, GGA/RMC by nmea::Decoder.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "localization/dead_reckoning.hpp"
#include "navgraph/base/angle.hpp"
#include "navgraph/base/random.hpp"
#include "nmea/decoder.hpp"
#include "odometry/decoders.hpp"
#include "sim/robot/robot.hpp"
#include "sim/robot/sensors.hpp"

namespace navgraph::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int64_t kEpochNs = 1797210557LL * 1000000000LL;  // 2026-12-14 01:09:17 UTC

std::string Strip(const std::string& line) {
  EXPECT_GE(line.size(), 2u);
  EXPECT_EQ(line.substr(line.size() - 2), "\r\n");
  return line.substr(0, line.size() - 2);
}

int64_t Ns(double t) { return static_cast<int64_t>(std::llround(t * 1e9)); }

// The truth of a drive along `route`, every 10 ms.
std::vector<RobotState> DriveRoute(const std::vector<Eigen::Vector2d>& route) {
  const RobotLimits limits;
  KinematicRobot robot(limits, RobotState{});
  RouteFollower follower(route, FollowerConfig{}, limits);
  std::vector<RobotState> states = {robot.state()};
  while (!follower.finished() && states.size() < 100000) {
    robot.Step(0.01, follower.Next(robot.state()));
    states.push_back(robot.state());
  }
  return states;
}

const std::vector<Eigen::Vector2d> kLRoute = {{0, 0}, {30, 0}, {30, 20}, {10, 20}};

struct WheelRun {
  std::vector<std::string> lines;
  localization::Pose2 pose;  // dead-reckoned from the decoded wheel speeds
  double distance = 0;
  int64_t left_ticks = 0;  // decoded, unwrapped from the first value
  int64_t right_ticks = 0;
};

// Encoders at 50 Hz over `states`, decoded by the real driver (nominal radius) and dead
// reckoned; with `truth_yaw` the heading comes from the true yaw rate, as with a perfect gyro.
WheelRun RunWheels(const std::vector<RobotState>& states, const WheelEncoderConfig& config,
                   bool truth_yaw = false, int decoder_bits = 32) {
  WheelEncoderSim sim(config);
  odometry::WheelConfig wheel;
  wheel.ticks_per_revolution = config.ticks_per_revolution;
  wheel.wheel_radius_left = config.wheel_radius;
  wheel.wheel_radius_right = config.wheel_radius;
  wheel.track_width = config.track_width;
  wheel.counter_bits = decoder_bits;
  wheel.require_checksum = true;
  odometry::WheelDecoder decoder(wheel);
  localization::DeadReckoner reckoner(config.track_width);
  WheelRun run;
  std::vector<msgs::WheelOdometry> out;
  // Every other state (50 Hz), and the last one.
  std::vector<size_t> samples;
  for (size_t i = 0; i < states.size(); i += 2) samples.push_back(i);
  if (samples.back() != states.size() - 1) samples.push_back(states.size() - 1);
  size_t prev = 0;
  for (const size_t i : samples) {
    const std::string line = sim.Sample(states[prev], states[i], kEpochNs + Ns(states[i].t));
    run.lines.push_back(line);
    out.clear();
    const auto issue = decoder.Feed(Strip(line), run.lines.size(), 0, out);
    EXPECT_FALSE(issue) << issue->message << " in " << line;
    if (out.size() != 1) continue;
    std::optional<double> yaw;
    if (truth_yaw && i > 0) {
      yaw = base::WrapAngle(states[i].theta - states[prev].theta) / (states[i].t - states[prev].t);
    }
    reckoner.Add(out[0].header.stamp_ns, out[0].left_speed, out[0].right_speed, yaw);
    run.left_ticks = out[0].left_ticks;
    run.right_ticks = out[0].right_ticks;
    prev = i;
  }
  run.pose = reckoner.pose();
  run.distance = reckoner.distance();
  return run;
}

WheelEncoderConfig Exact() {
  WheelEncoderConfig c;
  c.scale_error_left = 0;
  c.scale_error_right = 0;
  c.slip_sigma = 0;
  return c;
}

TEST(WheelEncoderSim, LinesParseAndDeadReckoningReproducesTheTruth) {
  const std::vector<RobotState> states = DriveRoute(kLRoute);
  const RobotState& end = states.back();
  ASSERT_GT(end.distance, 65.0);
  const WheelRun run = RunWheels(states, Exact());
  // The wire format: "$ODOM,<stamp_us>,<left>,<right>*hh\r\n", stamps in microseconds.
  ASSERT_FALSE(run.lines.empty());
  EXPECT_EQ(run.lines[0].rfind("$ODOM,1797210557000000,0,0*", 0), 0u) << run.lines[0];
  for (const std::string& line : run.lines) {
    const odometry::RecordOutcome r = odometry::ParseRecord(Strip(line), true);
    ASSERT_TRUE(r.record) << r.error;
    EXPECT_EQ(r.record->type, odometry::RecordType::kOdom);
  }
  // Only the tick quantisation (0.23 mm) separates the dead reckoning from the truth.
  EXPECT_NEAR(run.pose.x, end.x, 0.02);
  EXPECT_NEAR(run.pose.y, end.y, 0.02);
  EXPECT_NEAR(run.pose.theta, end.theta, 1e-3);
  EXPECT_NEAR(run.distance, end.distance, 0.01);
}

TEST(WheelEncoderSim, ScaleErrorShowsAsTheExpectedLengthError) {
  // 50 m straight: a wheel of true radius r(1 + e) reads 50 / (1 + e) with the nominal r.
  std::vector<RobotState> states;
  KinematicRobot robot(RobotLimits{}, RobotState{});
  states.push_back(robot.state());
  while (robot.state().distance < 50.0) {
    robot.Step(0.01, Command{1.0, 0.0});
    states.push_back(robot.state());
  }
  const double length = states.back().distance;
  WheelEncoderConfig config = Exact();
  config.scale_error_left = 0.005;
  config.scale_error_right = -0.003;
  const WheelRun run = RunWheels(states, config);
  const double per_tick = 2.0 * kPi * config.wheel_radius / config.ticks_per_revolution;
  const double left = static_cast<double>(run.left_ticks) * per_tick;
  const double right = static_cast<double>(run.right_ticks) * per_tick;
  EXPECT_NEAR(left, length / 1.005, 2 * per_tick);
  EXPECT_NEAR(right, length / 0.997, 2 * per_tick);
  EXPECT_NEAR(run.distance, 0.5 * (left + right), 1e-6);
  EXPECT_NEAR(run.distance / length, 0.5 * (1 / 1.005 + 1 / 0.997), 1e-5);
  // The difference bends the reckoned path left: Δθ = (right − left) / track.
  EXPECT_NEAR(run.pose.theta,
              base::WrapAngle((length / 0.997 - length / 1.005) / config.track_width), 1e-3);
}

TEST(WheelEncoderSim, WithAGyroTheRouteIsReproducedWithinTheScaleError) {
  const std::vector<RobotState> states = DriveRoute(kLRoute);
  const RobotState& end = states.back();
  const WheelEncoderConfig config;  // +0.5 % / −0.3 %, slip σ 0.2 %
  const WheelRun run = RunWheels(states, config, /*truth_yaw=*/true);
  const double mean_slip = config.slip_sigma * std::sqrt(2.0 / kPi);
  const double bound = (0.005 + 2.0 * mean_slip) * end.distance;
  EXPECT_LT(std::hypot(run.pose.x - end.x, run.pose.y - end.y), bound);
  // The length error is the mean scale error and the mean slip (over-counting by λ).
  EXPECT_NEAR(run.distance / end.distance, 0.5 * (1 / 1.005 + 1 / 0.997) * (1.0 + mean_slip), 3e-4);
}

TEST(WheelEncoderSim, CountersWrapAsTheProtocolDefines) {
  const std::vector<RobotState> states = DriveRoute(kLRoute);
  const WheelRun wide = RunWheels(states, Exact());
  WheelEncoderConfig narrow = Exact();
  narrow.counter_bits = 16;  // 65536 ticks = 16 turns = 15 m: wraps several times
  narrow.initial_left = 65000;
  narrow.initial_right = 100;
  const WheelRun wrapped = RunWheels(states, narrow, false, 16);
  EXPECT_EQ(wrapped.left_ticks - 65000, wide.left_ticks);
  EXPECT_EQ(wrapped.right_ticks - 100, wide.right_ticks);
  EXPECT_NEAR(wrapped.pose.x, wide.pose.x, 1e-9);
  EXPECT_NEAR(wrapped.pose.y, wide.pose.y, 1e-9);
  // Raw values stay within the counter.
  for (const std::string& line : wrapped.lines) {
    const auto r = odometry::ParseRecord(Strip(line), true);
    ASSERT_TRUE(r.record);
    EXPECT_GE(r.record->left_ticks, 0);
    EXPECT_LT(r.record->left_ticks, 65536);
    EXPECT_LT(r.record->right_ticks, 65536);
  }
  WheelEncoderConfig bad = Exact();
  bad.counter_bits = 8;
  bad.initial_left = 300;
  EXPECT_NE(Validate(bad).find("initial_left"), std::string::npos);
  EXPECT_THROW(WheelEncoderSim{bad}, std::invalid_argument);
  WheelEncoderSim sim(Exact());
  EXPECT_THROW(sim.Sample(RobotState{}, RobotState{}, -1), std::invalid_argument);
}

TEST(GyroSim, LinesParseAndTheirMeanMinusTheTruthIsTheBias) {
  GyroConfig config;
  config.bias = 0.01;
  config.bias_walk_sigma = 0.0;
  config.noise_sigma = 0.003;
  GyroSim gyro(config);
  odometry::ImuConfig imu_config;
  imu_config.require_checksum = true;
  odometry::ImuDecoder decoder(imu_config);
  RobotState truth;
  truth.speed = 1.2;
  truth.curvature = 0.25;  // 0.3 rad/s
  const int n = 20000;
  double sum = 0;
  double sum2 = 0;
  std::vector<msgs::Imu> out;
  for (int i = 0; i < n; ++i) {
    const std::string line = gyro.Sample(truth, kEpochNs + i * 10000000LL);  // 100 Hz
    if (i == 0) {
      EXPECT_EQ(line.rfind("$GYRO,1797210557000000,0.", 0), 0u) << line;
    }
    out.clear();
    const auto issue = decoder.Feed(Strip(line), i + 1, 0, out);
    ASSERT_FALSE(issue) << issue->message;
    ASSERT_EQ(out.size(), 1u);
    const double e = out[0].angular_velocity[2] - 0.3;
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n;
  const double sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, config.bias, 4.0 * config.noise_sigma / std::sqrt(n));
  EXPECT_NEAR(sigma, config.noise_sigma, 0.05 * config.noise_sigma);

  // Scale error without noise: (1 + s) ω + b exactly (to the 1e-7 of the format).
  GyroConfig scaled;
  scaled.bias = -0.004;
  scaled.bias_walk_sigma = 0;
  scaled.noise_sigma = 0;
  scaled.scale_error = 0.02;
  GyroSim exact(scaled);
  const auto r = odometry::ParseRecord(Strip(exact.Sample(truth, 0)), true);
  ASSERT_TRUE(r.record);
  EXPECT_NEAR(r.record->angular_velocity[2], 1.02 * 0.3 - 0.004, 1e-7);

  // The bias walks: after 1000 s its spread over seeds is σ_walk·sqrt(1000 s).
  GyroConfig walking;
  walking.bias = 0;
  walking.bias_walk_sigma = 1e-4;
  walking.noise_sigma = 0;
  double spread = 0;
  const int seeds = 200;
  for (int s = 0; s < seeds; ++s) {
    walking.seed = 100 + s;
    GyroSim g(walking);
    for (int i = 0; i <= 100; ++i) g.Sample(RobotState{}, i * 10000000000LL);  // 0.1 Hz
    spread += g.bias() * g.bias();
  }
  EXPECT_NEAR(std::sqrt(spread / seeds), 1e-4 * std::sqrt(1000.0), 0.15 * 1e-4 * std::sqrt(1000.0));
}

// Radii of curvature of WGS84 at a latitude: metres per radian north (M) and east (N cos φ).
Eigen::Vector2d MetresPerRadian(double latitude_deg) {
  const double a = 6378137.0;
  const double e2 = 6.69437999014e-3;
  const double phi = latitude_deg * kPi / 180.0;
  const double den = 1.0 - e2 * std::sin(phi) * std::sin(phi);
  return {a / std::sqrt(den) * std::cos(phi), a * (1.0 - e2) / (den * std::sqrt(den))};
}

struct GnssStats {
  std::vector<msgs::GnssFix> fixes;
  std::vector<double> east, north, up;
  double sigma_east = 0, sigma_north = 0, sigma_up = 0, mean_east = 0, mean_north = 0;
};

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}
double Sigma(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

constexpr double kLat = 48.137;
constexpr double kLon = 11.575;
constexpr double kAlt = 520.0;

GnssStats RunGnss(const GnssConfig& config, int n, double blocked, double lat = kLat,
                  double lon = kLon) {
  GnssSim sim(config);
  nmea::Decoder decoder;  // checksums required
  GnssStats st;
  uint64_t line = 0;
  for (int i = 0; i < n; ++i) {
    for (const std::string& text :
         sim.Sample(lat, lon, kAlt, 1.0, 90.0, kEpochNs + i * sim.period_ns(), blocked)) {
      const auto issue = decoder.Feed(Strip(text), ++line, 0, st.fixes);
      EXPECT_FALSE(issue) << issue->message << " in " << text;
    }
  }
  decoder.Flush(st.fixes);
  EXPECT_EQ(st.fixes.size(), static_cast<size_t>(n));
  const Eigen::Vector2d m = MetresPerRadian(lat);
  for (const msgs::GnssFix& f : st.fixes) {
    if (f.status == msgs::GnssFix::Status::kNoFix) continue;
    st.east.push_back((f.longitude - lon) * kPi / 180.0 * m.x());
    st.north.push_back((f.latitude - lat) * kPi / 180.0 * m.y());
    st.up.push_back(f.altitude - kAlt);
  }
  if (!st.east.empty()) {
    st.sigma_east = Sigma(st.east);
    st.sigma_north = Sigma(st.north);
    st.sigma_up = Sigma(st.up);
    st.mean_east = Mean(st.east);
    st.mean_north = Mean(st.north);
  }
  return st;
}

TEST(GnssSim, LinesParseWithTheRealDecoderAndCarryTimeDateAndFix) {
  GnssConfig config;
  config.horizontal_sigma = 0;
  config.vertical_sigma = 0;
  config.speed_sigma = 0;
  config.geoid_separation = 47.25;
  GnssSim sim(config);
  // Two epochs: the decoder sends the first one on its GGA, before it knows the stream
  // also has RMC (docs/formats.md); the second is a whole fix.
  const std::vector<std::string> first =
      sim.Sample(-33.9, -70.6, kAlt, 2.0, 45.0, kEpochNs - 750000000LL, 0.0);
  const int64_t stamp = kEpochNs + 250000000LL + 7000000LL;  // 01:09:17.257
  const std::vector<std::string> lines = sim.Sample(-33.9, -70.6, kAlt, 2.0, 45.0, stamp, 0.0);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].rfind("$GNGGA,010917.25,3354.0000000,S,07036.0000000,W,1,", 0), 0u)
      << lines[0];
  EXPECT_NE(lines[0].find(",472.750,M,47.250,M,,*"), std::string::npos) << lines[0];
  EXPECT_EQ(lines[1].rfind("$GNRMC,010917.25,A,3354.0000000,S,07036.0000000,W,", 0), 0u)
      << lines[1];
  EXPECT_NE(lines[1].find(",141226,,,A*"), std::string::npos) << lines[1];
  nmea::Decoder decoder;
  std::vector<msgs::GnssFix> fixes;
  std::vector<std::string> both = first;
  both.insert(both.end(), lines.begin(), lines.end());
  for (size_t i = 0; i < both.size(); ++i) {
    const auto issue = decoder.Feed(Strip(both[i]), i + 1, 0, fixes);
    ASSERT_FALSE(issue) << issue->message;
  }
  decoder.Flush(fixes);
  ASSERT_EQ(fixes.size(), 2u);
  const msgs::GnssFix& f = fixes[1];
  EXPECT_EQ(f.status, msgs::GnssFix::Status::kFix);
  EXPECT_NEAR(f.latitude, -33.9, 1e-8);
  EXPECT_NEAR(f.longitude, -70.6, 1e-8);
  EXPECT_NEAR(f.altitude, kAlt, 1e-3);                   // MSL + N: the ellipsoidal height back
  EXPECT_EQ(f.header.stamp_ns, kEpochNs + 250000000LL);  // to the 0.01 s of the time field
  EXPECT_NEAR(f.hdop, 0.8, 1e-9);
  EXPECT_GE(f.satellites, 13);
  EXPECT_LE(f.satellites, 14);
  EXPECT_TRUE(f.has_velocity);
  EXPECT_NEAR(f.speed, 2.0, 1e-3);
  EXPECT_NEAR(f.course, 45.0, 0.01);

  // A leap day in 2000: the two-digit year and the day roll over right.
  GnssSim leap(config);
  const auto day = leap.Sample(0.5, 0.5, 0, 0, 0, 951868799LL * 1000000000LL, 0.0);
  EXPECT_NE(day[1].find(",290200,"), std::string::npos) << day[1];
  EXPECT_EQ(day[1].rfind("$GNRMC,235959.00,", 0), 0u) << day[1];
}

TEST(GnssSim, FixesScatterWithTheConfiguredSigma) {
  GnssConfig config;
  config.correlated_share = 0.0;  // white: the sample statistics converge fast
  const GnssStats st = RunGnss(config, 4000, 0.0);
  ASSERT_EQ(st.east.size(), 4000u);
  EXPECT_NEAR(st.sigma_east, 1.5, 0.1);
  EXPECT_NEAR(st.sigma_north, 1.5, 0.1);
  EXPECT_NEAR(st.sigma_up, 3.0, 0.2);
  EXPECT_NEAR(st.mean_east, 0.0, 0.1);
  EXPECT_NEAR(st.mean_north, 0.0, 0.1);
}

TEST(GnssSim, TheSlowErrorIsGaussMarkov) {
  GnssConfig config;
  config.correlated_share = 1.0;
  config.correlation_time = 30.0;
  const GnssStats st = RunGnss(config, 12000, 0.0);  // 400 time constants at 1 Hz
  EXPECT_NEAR(st.sigma_east, 1.5, 0.25);
  EXPECT_NEAR(st.sigma_north, 1.5, 0.25);
  // The lag-one autocorrelation is exp(−Δt/τ).
  double num = 0;
  double den = 0;
  const double m = st.mean_east;
  for (size_t i = 1; i < st.east.size(); ++i) {
    num += (st.east[i] - m) * (st.east[i - 1] - m);
    den += (st.east[i - 1] - m) * (st.east[i - 1] - m);
  }
  EXPECT_NEAR(num / den, std::exp(-1.0 / 30.0), 0.01);
}

TEST(GnssSim, DegradesWithTheBlockedSkyAndLosesTheFix) {
  GnssConfig config;
  config.correlated_share = 0.0;
  config.rate_hz = 10.0;
  const GnssStats open = RunGnss(config, 2000, 0.0);
  const GnssStats half = RunGnss(config, 2000, 0.4);
  const GnssStats deep = RunGnss(config, 2000, 0.65);
  const GnssStats none = RunGnss(config, 200, 0.8);
  const auto mean_of = [](const GnssStats& s, auto field) {
    double sum = 0;
    for (const msgs::GnssFix& f : s.fixes) sum += field(f);
    return sum / static_cast<double>(s.fixes.size());
  };
  const auto sats = [](const msgs::GnssFix& f) { return static_cast<double>(f.satellites); };
  const auto hdop = [](const msgs::GnssFix& f) { return f.hdop; };
  EXPECT_GT(mean_of(open, sats), mean_of(half, sats) + 3);
  EXPECT_GT(mean_of(half, sats), mean_of(deep, sats) + 2);
  EXPECT_LT(mean_of(open, hdop), mean_of(half, hdop));
  EXPECT_LT(mean_of(half, hdop), mean_of(deep, hdop));
  EXPECT_GT(half.sigma_east, 1.5 * open.sigma_east);
  EXPECT_GT(deep.sigma_east, 1.5 * half.sigma_east);
  for (const msgs::GnssFix& f : open.fixes) EXPECT_EQ(f.status, msgs::GnssFix::Status::kFix);
  for (const msgs::GnssFix& f : deep.fixes) EXPECT_EQ(f.status, msgs::GnssFix::Status::kFix);
  // Blocked beyond no_fix_blocked: GGA quality 0 and RMC status V, no position.
  ASSERT_EQ(none.fixes.size(), 200u);
  EXPECT_TRUE(none.east.empty());
  for (const msgs::GnssFix& f : none.fixes) {
    EXPECT_EQ(f.status, msgs::GnssFix::Status::kNoFix);
    EXPECT_TRUE(std::isnan(f.latitude));
  }
  GnssSim sim(config);
  const auto lines = sim.Sample(kLat, kLon, kAlt, 1.0, 0.0, kEpochNs, 0.9);
  EXPECT_EQ(lines[0].rfind("$GNGGA,010917.00,,,,,0,", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("$GNRMC,010917.00,V,,,,,,,141226,,,N*", 0), 0u) << lines[1];
}

TEST(Sensors, SameSeedSameLinesOtherSeedOtherLines) {
  const std::vector<RobotState> states = DriveRoute({{0, 0}, {10, 0}, {10, 10}});
  const auto all = [&](uint64_t seed) {
    WheelEncoderConfig wc;
    wc.seed = seed;
    wc.slip_sigma = 0.05;
    GyroConfig gc;
    gc.seed = seed;
    GnssConfig nc;
    nc.seed = seed;
    WheelEncoderSim wheels(wc);
    GyroSim gyro(gc);
    GnssSim gnss(nc);
    std::string out;
    for (size_t i = 1; i < states.size(); ++i) {
      const int64_t stamp = kEpochNs + Ns(states[i].t);
      out += wheels.Sample(states[i - 1], states[i], stamp);
      out += gyro.Sample(states[i], stamp);
      if (i % 100 == 0) {
        for (const std::string& l : gnss.Sample(kLat, kLon + states[i].x * 1e-5, kAlt,
                                                states[i].speed, 90.0, stamp, 0.3)) {
          out += l;
        }
      }
    }
    return out;
  };
  const std::string a = all(7);
  EXPECT_EQ(a, all(7));
  EXPECT_NE(a, all(8));
  EXPECT_GT(a.size(), 10000u);
}

TEST(Sensors, ConfigsValidateWithNamedFields) {
  EXPECT_EQ(Validate(WheelEncoderConfig{}), "");
  EXPECT_EQ(Validate(GyroConfig{}), "");
  EXPECT_EQ(Validate(GnssConfig{}), "");
  GnssConfig gnss;
  gnss.rate_hz = 20;
  EXPECT_EQ(Validate(gnss), "rate_hz = 20. Violated constraint: 1 <= rate_hz <= 10");
  gnss = GnssConfig{};
  gnss.talker = "G";
  EXPECT_NE(Validate(gnss).find("talker"), std::string::npos);
  EXPECT_THROW(GnssSim{gnss}, std::invalid_argument);
  GyroConfig gyro;
  gyro.noise_sigma = -1;
  EXPECT_NE(Validate(gyro).find("noise_sigma = -1"), std::string::npos);
  WheelEncoderConfig wheel;
  wheel.ticks_per_revolution = 0;
  EXPECT_NE(Validate(wheel).find("ticks_per_revolution = 0"), std::string::npos);
}

TEST(Rng, UniformAndNormalAreSeededAndStandard) {
  base::Rng a(42);
  base::Rng b(42);
  double sum = 0;
  double sum2 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double x = a.Normal();
    EXPECT_EQ(x, b.Normal());
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.02);
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
  base::Rng u(1);
  for (int i = 0; i < 1000; ++i) {
    const double x = u.Uniform();
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 1.0);
  }
}

}  // namespace
}  // namespace navgraph::sim
