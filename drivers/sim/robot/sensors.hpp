#pragma once

// The robot's proprioceptive and GNSS sensors, simulated from the ground truth and
// written in their real wire formats, so the real drivers read them:
//
//   WheelEncoderSim  "$ODOM,<stamp_us>,<left>,<right>*hh\r\n"  drivers/odometry protocol
//   GyroSim          "$GYRO,<stamp_us>,<wz>*hh\r\n"            drivers/odometry protocol
//   GnssSim          "$GNGGA,...*hh\r\n" "$GNRMC,...*hh\r\n"   NMEA 0183, drivers/nmea
//
// (docs/formats.md, "Line protocols"). Each returned line ends with "\r\n", as a board
// or receiver sends it. Every error model is seeded (base::Rng, sim/world/random.hpp: the same
// numbers for the same seed on every platform); the models and their parameters are documented at
// their Config structs. SkyBlocked measures the share of the sky that buildings hide from the GNSS
// antenna, the input of GnssSim's urban-canyon model.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "navgraph/base/random.hpp"
#include "sim/robot/robot.hpp"
#include "sim/world/world.hpp"

namespace navgraph::sim {

// ---------------------------------------------------------------------------------------
// Wheel encoders.
//
// Model. Between two truth states the robot drove s = Δdistance and turned Δθ, so the
// left and right wheels rolled s ∓ Δθ·track_width/2 over the ground: exact for any
// motion, as an encoder counts the signed ∫(v ∓ ω·track_width/2) dt (Δθ is taken
// wrapped, so samples must be less than a half turn apart). A wheel's true radius is
// wheel_radius·(1 + scale_error_*): the encoder counts its rotation, so a driver
// configured with the nominal radius sees every distance divided by (1 + e). Slip: per
// sample and wheel, the wheel turns faster than it rolls, losing a fraction
// λ = |N(0, slip_sigma)| (at most 0.5) of its surface speed to the ground:
// rotation = ground / (r_true (1 − λ)); the encoders over-count by λ/(1 − λ), on
// average slip_sigma·sqrt(2/π). The rotation goes to ticks_per_revolution ticks per turn;
// the counter accumulates whole ticks (the fraction carries over, so no tick is lost)
// and is sent as the unsigned raw value modulo 2^counter_bits, wrapping as the protocol
// defines (WheelConfig::counter_bits).
struct WheelEncoderConfig {
  double ticks_per_revolution = 4096;  // ticks per wheel turn (after quadrature)
  double wheel_radius = 0.15;          // [m] nominal, what the driver is configured with
  double track_width = 0.5;            // [m] between the wheel contact points
  double scale_error_left = 0.005;     // true radius = nominal × (1 + this)
  double scale_error_right = -0.003;   // true radius = nominal × (1 + this)
  double slip_sigma = 0.002;           // σ of the fraction of speed lost per sample
  int counter_bits = 32;               // width of the board's counters, 2..64 [bits]
  uint64_t initial_left = 0;           // raw counter values at the start
  uint64_t initial_right = 0;
  uint64_t seed = 1;
};

// "" when valid, else the field, its value and the violated constraint.
std::string Validate(const WheelEncoderConfig& config);

// Thread-compatible.
class WheelEncoderSim {
 public:
  using Config = WheelEncoderConfig;
  // Throws std::invalid_argument with Validate's message for an invalid config.
  explicit WheelEncoderSim(const Config& config);
  // The line for a sample at stamp_ns (≥ 0, the board's clock [ns]; sent in µs) after the
  // robot moved from truth_prev to truth_now. The first call usually has prev == now.
  std::string Sample(const RobotState& truth_prev, const RobotState& truth_now, int64_t stamp_ns);
  // Unwrapped tick counts since the start (what the driver reports, minus the initial value).
  int64_t left_ticks() const { return left_count_; }
  int64_t right_ticks() const { return right_count_; }

 private:
  Config config_;
  base::Rng random_;
  int64_t left_count_ = 0;
  int64_t right_count_ = 0;
  double left_fraction_ = 0.0;  // ticks not yet whole
  double right_fraction_ = 0.0;
};

// ---------------------------------------------------------------------------------------
// Gyro (yaw rate).
//
// Model: ω_measured = (1 + scale_error)·ω_true + b + n, with ω_true = v·κ of the truth
// state, a bias b that starts at `bias` and walks as b += N(0, bias_walk_sigma²·Δt) over
// each stamp step Δt (a rate random walk), and white noise n ~ N(0, noise_sigma²) per
// sample (an angle random walk ARW [rad/√s] sampled at f [Hz] has
// noise_sigma = ARW·sqrt(f); 0.002 rad/s at 100 Hz is ARW 2e-4 rad/√s ≈ 0.7°/√h).
// Written with 7 decimals (1e-7 rad/s).
struct GyroConfig {
  double bias = 0.002;            // [rad/s] at the start
  double bias_walk_sigma = 1e-5;  // [rad/s/√s] rate random walk of the bias
  double noise_sigma = 0.002;     // [rad/s] white noise per sample
  double scale_error = 0.0;       // relative, measured = (1 + this) × true
  uint64_t seed = 2;
};

std::string Validate(const GyroConfig& config);

// Thread-compatible.
class GyroSim {
 public:
  using Config = GyroConfig;
  explicit GyroSim(const Config& config);
  // The line for the yaw rate of `truth` at stamp_ns (≥ 0, the board's clock [ns]).
  std::string Sample(const RobotState& truth, int64_t stamp_ns);
  double bias() const { return bias_; }  // [rad/s], the current bias

 private:
  Config config_;
  base::Rng random_;
  double bias_ = 0.0;
  std::optional<int64_t> last_stamp_ns_;
};

// ---------------------------------------------------------------------------------------
// GNSS receiver.
//
// Model. The position error has, per axis (east, north, up), a slow part — a first-order
// Gauss–Markov process x' = φ x + sqrt(1 − φ²) σ w, φ = exp(−Δt/correlation_time),
// started in its stationary distribution — carrying correlated_share of the variance,
// and white noise carrying the rest; in the open sky its total σ is horizontal_sigma
// (east and north each) and vertical_sigma. Urban canyon: with a share b = sky_blocked of
// the sky hidden (SkyBlocked), the receiver tracks round(satellites_open_sky·(1 − b)) ± 1
// satellites, its HDOP grows as hdop_open_sky / (1 − b)^1.5 and every σ with it
// (σ(b) = σ·HDOP(b)/hdop_open_sky), and reflected signals add a multipath error: a
// Gauss–Markov process of σ multipath_sigma·b per horizontal axis and time constant
// multipath_time, a bias over a few seconds. With b > no_fix_blocked or fewer than 4
// satellites there is no fix: GGA quality 0 and RMC status V, with empty position fields.
// The velocity (RMC speed and course) gets white noise of speed_sigma per axis.
//
// Sentences. GGA (time, position, quality 1, satellites, HDOP, MSL altitude
// = altitude − geoid_separation, geoid separation) and RMC (time, status, position,
// speed [knots], course, date, mode A|N), from `talker`, with checksums; the time
// hhmmss.ss and date ddmmyy are the UTC of the stamp (truncated to 0.01 s), positions
// ddmm.mmmmmmm.
struct GnssConfig {
  std::string talker = "GN";       // two letters: GP (GPS), GN (multi-constellation), ...
  double rate_hz = 1.0;            // [Hz] 1..10: the rate the caller samples at
  double horizontal_sigma = 1.5;   // [m] per horizontal axis, open sky
  double vertical_sigma = 3.0;     // [m] open sky
  double correlated_share = 0.7;   // [0, 1]: share of the variance that is Gauss–Markov
  double correlation_time = 60.0;  // [s] of the Gauss–Markov part
  double speed_sigma = 0.05;       // [m/s] per horizontal velocity axis
  int satellites_open_sky = 14;    // tracked with the whole sky visible
  double hdop_open_sky = 0.8;      // HDOP with the whole sky visible
  double multipath_sigma = 5.0;    // [m] per horizontal axis with the whole sky hidden
  double multipath_time = 10.0;    // [s] time constant of the multipath error
  double no_fix_blocked = 0.7;     // no fix when sky_blocked exceeds this
  double geoid_separation = 0.0;   // [m] N: MSL altitude = ellipsoidal altitude − N
  uint64_t seed = 3;
};

std::string Validate(const GnssConfig& config);

// Thread-compatible.
class GnssSim {
 public:
  using Config = GnssConfig;
  explicit GnssSim(const Config& config);
  // The GGA and RMC lines of a fix of the true antenna position (latitude, longitude
  // [deg] WGS84, altitude [m] above the ellipsoid), true speed [m/s] and course [deg,
  // clockwise from north], at utc_stamp_ns [ns since 1970-01-01 UTC, ≥ 0], with the
  // share sky_blocked ∈ [0, 1] of the sky hidden (clamped; NaN counts as 1).
  std::vector<std::string> Sample(double latitude, double longitude, double altitude, double speed,
                                  double course_deg, int64_t utc_stamp_ns, double sky_blocked);
  int64_t period_ns() const;  // 1 / rate_hz

 private:
  Config config_;
  base::Rng random_;
  std::optional<int64_t> last_stamp_ns_;
  Eigen::Vector3d slow_ = Eigen::Vector3d::Zero();       // unit-variance Gauss–Markov e, n, u
  Eigen::Vector2d multipath_ = Eigen::Vector2d::Zero();  // unit-variance Gauss–Markov e, n
};

// ---------------------------------------------------------------------------------------
// Sky occlusion.
//
// The share of the sky above the elevation mask m that the buildings hide from an
// antenna at `position`, antenna_height above the ground. For each of azimuth_rays
// azimuths φ the highest wall in range gives the elevation E(φ) = atan((h − antenna)/d)
// of the building's top at horizontal distance d; the hidden sky of that azimuth is the
// solid angle between m and E, ∝ sin E − sin m, so
//   blocked = mean over φ of (sin max(E(φ), m) − sin m) / (1 − sin m).
// (Between two infinite walls of height H above the antenna, w apart, with m = 0 this
// is (2/π)·atan(2H/w): one half for H = w/2.) Walls are the edges of the footprints
// (outer rings and holes); edges wholly beyond max_range are skipped, and each edge
// visits only the rays of the azimuths it spans, so a call costs O(edges + hits).
struct SkyConfig {
  int azimuth_rays = 360;            // azimuths sampled around the horizon
  double elevation_mask_deg = 10.0;  // [deg] satellites below it do not count
  double max_range = 150.0;          // [m] buildings farther away are ignored
};

std::string Validate(const SkyConfig& config);

// Throws std::invalid_argument with Validate's message for an invalid config.
double SkyBlocked(const WorldDescription& world, const Eigen::Vector2d& position,
                  double antenna_height, const SkyConfig& config = {});

}  // namespace navgraph::sim
