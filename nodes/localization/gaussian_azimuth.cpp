#include "localization/gaussian_azimuth.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "navgraph/base/violation.hpp"

namespace navgraph::localization {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// An angle modulo π, in [0, π).
double ModPi(double a) {
  a = std::fmod(a, kPi);
  return a < 0.0 ? a + kPi : (a >= kPi ? 0.0 : a);
}

// The difference a − b of two angles modulo π, in [−π/2, π/2).
double DiffModPi(double a, double b) {
  double d = std::fmod(a - b + kPi / 2, kPi);
  if (d < 0.0) d += kPi;
  return d - kPi / 2;
}

struct Moments {
  double n = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();

  void Add(const Eigen::Vector3d& p) {
    n += 1;
    sum += p;
    outer += p * p.transpose();
  }
  void Add(const Moments& m) {
    n += m.n;
    sum += m.sum;
    outer += m.outer;
  }
};

int64_t VoxelKey(int64_t i, int64_t j, int64_t k) {
  constexpr int64_t kBias = int64_t{1} << 20;  // ±2^20 voxels each way
  return ((i + kBias) << 42) | ((j + kBias) << 21) | (k + kBias);
}

struct Weighted {
  double angle = 0.0;  // [0, π)
  double weight = 0.0;
};

struct Peak {
  double angle = 0.0;
  double weight = 0.0;
  double variance = 0.0;
};

// Peaks of weighted angles modulo π: the bin whose window (±window) holds the most weight,
// its angles' mean (on doubled angles, so that the mean wraps correctly) and variance;
// its angles removed; again, up to max_peaks or while a peak holds min_share of the total.
std::vector<Peak> Peaks(std::vector<Weighted> items, double bin, double window, double min_share,
                        int max_peaks) {
  std::vector<Peak> peaks;
  double total = 0.0;
  for (const Weighted& w : items) total += w.weight;
  if (total <= 0.0) return peaks;
  const int bins = std::max(1, static_cast<int>(std::lround(kPi / bin)));
  const int half = std::max(0, static_cast<int>(std::floor(window / bin)));
  while (static_cast<int>(peaks.size()) < max_peaks && !items.empty()) {
    std::vector<double> histogram(bins, 0.0);
    for (const Weighted& w : items)
      histogram[std::min(bins - 1, static_cast<int>(w.angle / kPi * bins))] += w.weight;
    int best = 0;
    double best_sum = -1.0;
    for (int b = 0; b < bins; ++b) {
      double sum = 0.0;
      for (int o = -half; o <= half; ++o) sum += histogram[((b + o) % bins + bins) % bins];
      if (sum > best_sum) best_sum = sum, best = b;
    }
    if (best_sum < min_share * total) break;
    const double centre = (best + 0.5) * kPi / bins;
    double c = 0.0, s = 0.0, weight = 0.0;
    std::vector<Weighted> rest, gathered;
    for (const Weighted& w : items) {
      if (std::abs(DiffModPi(w.angle, centre)) <= window) {
        c += w.weight * std::cos(2 * w.angle);
        s += w.weight * std::sin(2 * w.angle);
        weight += w.weight;
        gathered.push_back(w);
      } else {
        rest.push_back(w);
      }
    }
    Peak p;
    p.angle = ModPi(0.5 * std::atan2(s, c));
    p.weight = weight;
    double var = 0.0;
    for (const Weighted& w : gathered) var += w.weight * std::pow(DiffModPi(w.angle, p.angle), 2);
    p.variance = weight > 0.0 ? var / weight : 0.0;
    peaks.push_back(p);
    items = std::move(rest);
  }
  return peaks;
}

}  // namespace

std::string Validate(const GaussianAzimuthConfig& c) {
  std::ostringstream e;
  if (!(c.max_range > 0.0)) base::AddViolation(e, "max_range", c.max_range, "max_range > 0");
  if (!(c.voxel > 0.0)) base::AddViolation(e, "voxel", c.voxel, "voxel > 0");
  if (c.min_points < 3) base::AddViolation(e, "min_points", c.min_points, "min_points >= 3");
  if (!(c.vertical_tolerance_deg >= 0.0 && c.vertical_tolerance_deg < 90.0))
    base::AddViolation(e, "vertical_tolerance_deg", c.vertical_tolerance_deg,
                       "0 <= vertical_tolerance_deg < 90");
  if (!(c.max_flatness > 0.0 && c.max_flatness <= 1.0))
    base::AddViolation(e, "max_flatness", c.max_flatness, "0 < max_flatness <= 1");
  if (!(c.bin_deg > 0.0 && c.bin_deg <= 30.0))
    base::AddViolation(e, "bin_deg", c.bin_deg, "0 < bin_deg <= 30");
  if (!(c.peak_window_deg >= c.bin_deg && c.peak_window_deg <= 45.0))
    base::AddViolation(e, "peak_window_deg", c.peak_window_deg, "bin_deg <= peak_window_deg <= 45");
  if (!(c.min_rate >= 0.0 && c.min_rate <= 1.0))
    base::AddViolation(e, "min_rate", c.min_rate, "0 <= min_rate <= 1");
  if (c.max_dominant < 1)
    base::AddViolation(e, "max_dominant", c.max_dominant, "max_dominant >= 1");
  return e.str();
}

std::string Validate(const AzimuthMatchConfig& c) {
  std::ostringstream e;
  if (!(c.match_window_deg > 0.0 && c.match_window_deg <= 45.0))
    base::AddViolation(e, "match_window_deg", c.match_window_deg, "0 < match_window_deg <= 45");
  if (!(c.min_map_length >= 0.0))
    base::AddViolation(e, "min_map_length", c.min_map_length, "min_map_length >= 0");
  if (!(c.max_disagreement_deg > 0.0))
    base::AddViolation(e, "max_disagreement_deg", c.max_disagreement_deg,
                       "max_disagreement_deg > 0");
  if (!(c.map_variance_deg2 > 0.0))
    base::AddViolation(e, "map_variance_deg2", c.map_variance_deg2, "map_variance_deg2 > 0");
  return e.str();
}

GaussianMap DominantNormals(std::span<const msgs::Point> cloud,
                            const GaussianAzimuthConfig& config) {
  if (const std::string e = Validate(config); !e.empty()) throw std::invalid_argument(e);
  GaussianMap out;
  // The moments of every voxel.
  std::unordered_map<int64_t, Moments> voxels;
  voxels.reserve(cloud.size() / 4 + 1);
  const double inv = 1.0 / config.voxel;
  const double range2 = config.max_range * config.max_range;
  for (const msgs::Point& p : cloud) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    const Eigen::Vector3d q(p.x, p.y, p.z);
    if (q.squaredNorm() > range2) continue;
    ++out.points_used;
    const int64_t key = VoxelKey(static_cast<int64_t>(std::floor(q.x() * inv)),
                                 static_cast<int64_t>(std::floor(q.y() * inv)),
                                 static_cast<int64_t>(std::floor(q.z() * inv)));
    voxels[key].Add(q);
  }
  // A normal per voxel, from it and its 26 neighbours; the wall normals weighted by the
  // voxel's own points.
  const double max_nz = std::sin(config.vertical_tolerance_deg * kDeg);
  std::vector<Weighted> walls;
  std::vector<std::pair<int64_t, Eigen::Vector2d>> wall_voxels;
  for (const auto& [key, own] : voxels) {
    constexpr int64_t kMask = (int64_t{1} << 21) - 1;
    const int64_t i = key >> 42, j = (key >> 21) & kMask, k = key & kMask;
    Moments m;
    for (int64_t di = -1; di <= 1; ++di)
      for (int64_t dj = -1; dj <= 1; ++dj)
        for (int64_t dk = -1; dk <= 1; ++dk) {
          const auto it = voxels.find(((i + di) << 42) | ((j + dj) << 21) | (k + dk));
          if (it != voxels.end()) m.Add(it->second);
        }
    if (m.n < config.min_points) continue;
    const Eigen::Vector3d mean = m.sum / m.n;
    const Eigen::Matrix3d cov = m.outer / m.n - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(cov);
    const Eigen::Vector3d lambda = eig.eigenvalues();  // ascending
    if (!(lambda(1) > 0.0) || lambda(0) > config.max_flatness * lambda(1)) continue;
    const Eigen::Vector3d n = eig.eigenvectors().col(0);
    if (std::abs(n.z()) > max_nz) continue;
    walls.push_back({ModPi(std::atan2(n.y(), n.x())), own.n});
    out.wall_points += static_cast<size_t>(own.n);
    wall_voxels.emplace_back(key, (own.sum / own.n).head<2>());
  }
  std::sort(wall_voxels.begin(), wall_voxels.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  out.walls.reserve(wall_voxels.size());
  for (const auto& [key, xy] : wall_voxels) out.walls.push_back(xy);
  // Peaks are merged in a fixed order whatever the hash map's: by angle.
  std::sort(walls.begin(), walls.end(),
            [](const Weighted& a, const Weighted& b) { return a.angle < b.angle; });
  for (const Peak& p : Peaks(std::move(walls), config.bin_deg * kDeg, config.peak_window_deg * kDeg,
                             config.min_rate, config.max_dominant)) {
    DominantNormal d;
    d.angle = p.angle;
    d.rate = p.weight / static_cast<double>(out.wall_points);
    d.variance = p.variance;
    d.points = static_cast<size_t>(p.weight);
    out.dominant.push_back(d);
  }
  return out;
}

std::vector<MapDirection> MapDirections(std::span<const std::pair<double, double>> walls,
                                        const GaussianAzimuthConfig& config) {
  std::vector<Weighted> items;
  items.reserve(walls.size());
  for (const auto& [angle, length] : walls)
    if (length > 0.0) items.push_back({ModPi(angle), length});
  std::sort(items.begin(), items.end(),
            [](const Weighted& a, const Weighted& b) { return a.angle < b.angle; });
  std::vector<MapDirection> out;
  for (const Peak& p :
       Peaks(std::move(items), config.bin_deg * kDeg, config.peak_window_deg * kDeg, 0.0, 16))
    out.push_back({p.angle, p.weight});
  return out;
}

AzimuthCorrection MatchAzimuth(const GaussianMap& observed, double predicted_heading,
                               std::span<const MapDirection> map,
                               const AzimuthMatchConfig& config) {
  if (const std::string e = Validate(config); !e.empty()) throw std::invalid_argument(e);
  AzimuthCorrection out;
  if (observed.dominant.empty()) {
    out.reason = "no dominant wall normal in the cloud";
    return out;
  }
  if (std::none_of(map.begin(), map.end(),
                   [&](const MapDirection& m) { return m.length >= config.min_map_length; })) {
    out.reason = "no wall of the map in range";
    return out;
  }
  std::vector<std::pair<double, double>> pairs;  // correction, variance
  for (const DominantNormal& d : observed.dominant) {
    const double world = ModPi(d.angle + predicted_heading);
    const MapDirection* best = nullptr;
    double best_diff = 0.0;
    for (const MapDirection& m : map) {
      if (m.length < config.min_map_length) continue;
      const double diff = DiffModPi(m.angle, world);
      if (best == nullptr || std::abs(diff) < std::abs(best_diff)) best = &m, best_diff = diff;
    }
    if (best == nullptr || std::abs(best_diff) > config.match_window_deg * kDeg) continue;
    const double variance =
        d.variance / std::max<double>(1.0, static_cast<double>(d.points)) / std::max(d.rate, 1e-3) +
        config.map_variance_deg2 * kDeg * kDeg;
    pairs.emplace_back(best_diff, variance);
  }
  if (pairs.empty()) {
    out.reason = "no dominant normal within " + std::to_string(config.match_window_deg) +
                 " deg of a map wall direction";
    return out;
  }
  double information = 0.0, weighted = 0.0;
  for (const auto& [c, v] : pairs) {
    information += 1.0 / v;
    weighted += c / v;
  }
  const double correction = weighted / information;
  for (const auto& [c, v] : pairs) {
    if (std::abs(c - correction) > config.max_disagreement_deg * kDeg) {
      std::ostringstream why;
      why << "the dominant normals disagree: corrections of " << c / kDeg << " and "
          << correction / kDeg << " deg";
      out.reason = why.str();
      return out;
    }
  }
  out.valid = true;
  out.correction = correction;
  out.variance = 1.0 / information;
  out.pairs = static_cast<int>(pairs.size());
  return out;
}

}  // namespace navgraph::localization
