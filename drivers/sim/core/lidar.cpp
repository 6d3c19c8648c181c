#include "sim/core/lidar.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/random.hpp"
#include "velodyne/hdl32e_encoder.hpp"

namespace navgraph::sim {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// Counter-based noise of one firing (SplitMix64 of the seed and the firing's index;
// Steele et al. 2014): independent of the order and number of other draws.
class FiringNoise {
 public:
  FiringNoise(uint64_t seed, uint64_t firing) : key_(Mix(seed ^ Mix(firing))) {}
  double Uniform(uint64_t k) const { return static_cast<double>(Mix(key_ + k) >> 11) * 0x1.0p-53; }
  // Two independent standard normals (Marsaglia's polar method: no sine or cosine; the
  // draws after the rejected pairs are the firing's next counters).
  std::pair<double, double> Normals() const {
    for (uint64_t k = 2;; k += 2) {
      const double u = 2.0 * Uniform(k) - 1.0, v = 2.0 * Uniform(k + 1) - 1.0;
      const double s = u * u + v * v;
      if (s >= 1.0 || s == 0.0) continue;
      const double f = std::sqrt(-2.0 * std::log(s) / s);
      return {u * f, v * f};
    }
  }

 private:
  static uint64_t Mix(uint64_t x) { return base::SplitMix64(x); }
  uint64_t key_;
};
constexpr int64_t kHourNs = int64_t{3600} * 1'000'000'000;

}  // namespace

std::string Validate(const LidarConfig& c) {
  std::ostringstream e;
  if (!(c.rotation_hz >= 5.0 && c.rotation_hz <= 20.0))
    e << "rotation_hz: " << c.rotation_hz << " is outside the HDL-32E's 5–20 Hz\n";
  if (!(c.min_range >= 0.0)) e << "min_range: " << c.min_range << " must be ≥ 0\n";
  if (!(c.max_range > c.min_range && c.max_range <= 130.0))
    e << "max_range: " << c.max_range << " must be in (min_range, 130] m\n";
  if (!(c.range_noise >= 0.0 && c.range_noise < 1.0))
    e << "range_noise: " << c.range_noise << " must be in [0, 1) m\n";
  if (!(c.detection_s50 >= 0.0)) e << "detection_s50: must be ≥ 0\n";
  if (!(c.detection_softness > 0.0)) e << "detection_softness: must be > 0\n";
  if (!(c.max_incidence_deg > 0.0 && c.max_incidence_deg <= 90.0))
    e << "max_incidence_deg: " << c.max_incidence_deg << " must be in (0, 90]\n";
  if (!(c.intensity_noise >= 0.0)) e << "intensity_noise: must be ≥ 0\n";
  if (!(c.intensity_gain > 0.0)) e << "intensity_gain: must be > 0\n";
  if (!c.mount.allFinite() || !std::isfinite(c.mount_yaw)) e << "mount: must be finite\n";
  std::string s = e.str();
  if (!s.empty()) s.pop_back();
  return s;
}

Hdl32eSim::Hdl32eSim(const LidarConfig& config, int64_t epoch_ns)
    : config_(config),
      calibration_(velodyne::LoadCalibration(config.calibration)),
      epoch_ns_(epoch_ns) {
  if (const std::string e = Validate(config); !e.empty()) throw std::invalid_argument(e);
  for (int j = 0; j < velodyne::kHdl32eLasers; ++j) {
    const velodyne::LaserCorrection& l = calibration_.lasers[j];
    lasers_[j] = {std::cos(l.vertical_deg * kDegToRad),
                  std::sin(l.vertical_deg * kDegToRad),
                  l.vertical_offset_m,
                  l.horizontal_offset_m,
                  l.distance_m,
                  l.rotational_deg * kDegToRad,
                  std::cos(l.rotational_deg * kDegToRad),
                  std::sin(l.rotational_deg * kDegToRad)};
  }
  cos_azimuth_.resize(36000);
  sin_azimuth_.resize(36000);
  for (int a = 0; a < 36000; ++a) {
    cos_azimuth_[a] = std::cos(a * 0.01 * kDegToRad);
    sin_azimuth_[a] = std::sin(a * 0.01 * kDegToRad);
  }
}

double Hdl32eSim::next_time() const {
  return static_cast<double>(packet_index_) * velodyne::kBlocksPerPacket *
         velodyne::kFiringCycleUs * 1e-6;
}

void Hdl32eSim::Next(const RayCaster& world,
                     const std::function<Eigen::Isometry3d(double)>& sensor_pose,
                     LidarPacket* out) {
  using velodyne::kBlocksPerPacket;
  using velodyne::kHdl32eLasers;
  constexpr double kCycle = velodyne::kFiringCycleUs * 1e-6;
  constexpr double kSpacing = velodyne::kLaserSpacingUs * 1e-6;
  const double t0 = next_time();
  // The encoder azimuth [0.01°] of firing cycle n, counting clockwise from t = 0.
  const double counts_per_cycle = 36000.0 * config_.rotation_hz * kCycle;
  const uint64_t first_cycle = packet_index_ * kBlocksPerPacket;
  auto encoder = [&](uint64_t cycle) {
    return static_cast<int64_t>(std::floor(static_cast<double>(cycle) * counts_per_cycle));
  };
  const double cos_max_incidence = std::cos(config_.max_incidence_deg * kDegToRad);
  const double max_range = config_.max_range;

  std::array<velodyne::FiringBlock, kBlocksPerPacket> blocks{};
  std::array<Eigen::Vector3f, kHdl32eLasers> directions, origins;
  std::array<Hit, kHdl32eLasers> hits;
  out->returns = 0;
  for (int b = 0; b < kBlocksPerPacket; ++b) {
    const int64_t a0 = encoder(first_cycle + b);
    // The decoder's step for the lasers of a cycle: to the next cycle of the packet, and
    // for the last one the step before it.
    const int64_t delta = b + 1 < kBlocksPerPacket ? encoder(first_cycle + b + 1) - a0
                                                   : a0 - encoder(first_cycle + b - 1);
    blocks[b].azimuth = static_cast<uint16_t>(a0 % 36000);
    const double tb = t0 + b * kCycle;
    // One pose per firing cycle (46 µs: 0.07 mm at 1.5 m/s).
    const Eigen::Isometry3d pose = sensor_pose(tb + 0.5 * kHdl32eLasers * kSpacing);
    const Eigen::Matrix3d rotation = pose.linear();
    for (int j = 0; j < kHdl32eLasers; ++j) {
      const Laser& l = lasers_[j];
      // The azimuth the decoder gives this laser (it interpolates across the cycle).
      const auto counts = static_cast<size_t>(((a0 % 36000) + (delta * j + 20) / 40) % 36000);
      double ca = cos_azimuth_[counts], sa = sin_azimuth_[counts];
      if (l.rotation_rad != 0.0) {  // the angle a - rot
        const double c = ca * l.cos_rotation + sa * l.sin_rotation;
        sa = sa * l.cos_rotation - ca * l.sin_rotation;
        ca = c;
      }
      const Eigen::Vector3d d(l.cos_vert * ca, -l.cos_vert * sa, l.sin_vert);
      const Eigen::Vector3d o(-l.vert_offset * l.sin_vert * ca + l.horiz_offset * sa,
                              l.vert_offset * l.sin_vert * sa + l.horiz_offset * ca,
                              l.vert_offset * l.cos_vert);
      directions[j] = (rotation * d).cast<float>();
      origins[j] = (pose * o).cast<float>();
    }
    world.Cast(origins, directions, static_cast<float>(max_range), hits);
    for (int j = 0; j < kHdl32eLasers; ++j) {
      const Hit& h = hits[j];
      const int slot = b * kHdl32eLasers + j;
      out->label[slot] = 0;
      out->instance[slot] = 0;
      blocks[b].distance[j] = 0;
      blocks[b].intensity[j] = 0;
      if (!h.hit || h.distance < config_.min_range || h.distance > max_range) continue;
      // The noise of a firing is a function of (seed, firing): a change in one return does
      // not shift the noise of all the others, and a miss costs nothing.
      FiringNoise noise(config_.seed, (first_cycle + b) * kHdl32eLasers + j);
      const double cos_incidence = std::abs(static_cast<double>(h.normal.dot(directions[j])));
      if (cos_incidence < cos_max_incidence) continue;
      const MaterialProperties& m = PropertiesOf(h.material);
      const double c2 = cos_incidence * cos_incidence;
      const double retro = m.retro * c2 * c2;
      const double albedo = m.reflectivity + retro;
      const double r = h.distance;
      const double strength = albedo * cos_incidence / (r * r);
      if (config_.detection_s50 > 0.0) {
        const double ratio = config_.detection_s50 / strength;
        const double p = 1.0 / (1.0 + (config_.detection_softness == 0.5
                                           ? ratio * ratio
                                           : std::pow(ratio, 1.0 / config_.detection_softness)));
        if (noise.Uniform(0) >= p) continue;
      }
      if (noise.Uniform(1) < m.dropout * (2.0 - cos_incidence)) continue;
      const auto [n_range, n_intensity] = noise.Normals();
      const double measured = r + config_.range_noise * n_range - lasers_[j].distance_correction;
      const uint16_t counts = velodyne::DistanceCounts(measured);
      if (counts == 0) continue;
      const double intensity =
          config_.intensity_gain * (m.reflectivity * (0.3 + 0.7 * cos_incidence)) + 255.0 * retro +
          config_.intensity_noise * n_intensity;
      blocks[b].distance[j] = counts;
      blocks[b].intensity[j] =
          static_cast<uint8_t>(std::clamp(std::floor(intensity + 0.5), 1.0, 255.0));
      out->label[slot] = h.label;
      out->instance[slot] = h.instance;
      ++out->returns;
    }
  }
  out->first_firing = t0;
  out->last_firing = t0 + (kBlocksPerPacket - 1) * kCycle + (kHdl32eLasers - 1) * kSpacing;
  const int64_t stamp_ns = epoch_ns_ + static_cast<int64_t>(std::llround(out->last_firing * 1e9));
  const auto past_hour_us =
      static_cast<uint32_t>(((stamp_ns % kHourNs) + kHourNs) % kHourNs / 1000);
  velodyne::EncodePacket(blocks, past_hour_us, velodyne::ReturnMode::kStrongest, out->data);
  ++packet_index_;
}

}  // namespace navgraph::sim
