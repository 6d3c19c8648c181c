#include "perception/human_remover.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/violation.hpp"

namespace navgraph::perception {
namespace {

// The bucket grid of RemoveHumans has at most this many cells per side: enough that the
// few regions of a revolution cover a small part of it, small enough to build per call.
constexpr int kGridSide = 64;
// Its cells are never smaller than this [m], about a person's footprint.
constexpr float kMinCell = 0.25f;

void CheckNonNegative(std::ostringstream& out, const char* field, float value,
                      const char* constraint) {
  if (!(value >= 0.f) || std::isinf(value)) base::AddViolation(out, field, value, constraint);
}

bool IsFinite(const msgs::Point& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

// A region with the margins added, ready for the point test.
struct Box {
  float cx, cy;  // centre
  float c, s;    // cos and sin of the yaw
  float hx, hy;  // half extents with the margin
  float z_lo, z_hi;

  bool Contains(float x, float y, float z) const {
    const float dx = x - cx;
    const float dy = y - cy;
    return std::abs(c * dx + s * dy) <= hx && std::abs(c * dy - s * dx) <= hy && z >= z_lo &&
           z <= z_hi;
  }
};

void CheckRegion(const PersonRegion& r, std::size_t i) {
  const bool finite = r.center.allFinite() && r.half_extent.allFinite() && std::isfinite(r.yaw) &&
                      std::isfinite(r.z_min) && std::isfinite(r.z_max);
  std::string error;
  if (!finite) {
    error = "is not finite";
  } else if (r.half_extent.minCoeff() < 0.f) {
    error = "has a negative half_extent";
  } else if (r.z_min > r.z_max) {
    error = "has z_min > z_max";
  } else {
    return;
  }
  throw std::invalid_argument("RemoveHumans: regions[" + std::to_string(i) + "] " + error);
}

}  // namespace

std::string Validate(const HumanRemoverConfig& config) {
  std::ostringstream out;
  CheckNonNegative(out, "margin", config.margin, "margin >= 0 and finite");
  CheckNonNegative(out, "margin_below", config.margin_below, "margin_below >= 0 and finite");
  CheckNonNegative(out, "margin_above", config.margin_above, "margin_above >= 0 and finite");
  if (std::isnan(config.min_score)) {
    base::AddViolation(out, "min_score", config.min_score, "min_score is not NaN");
  }
  CheckNonNegative(out, "coast_sigma_scale", config.coast_sigma_scale,
                   "coast_sigma_scale >= 0 and finite");
  CheckNonNegative(out, "max_coast_growth", config.max_coast_growth,
                   "max_coast_growth >= 0 and finite");
  return out.str();
}

bool FitRegion(std::span<const msgs::Point> cloud, std::span<const uint32_t> indices,
               PersonRegion* region) {
  // The x–y mean and covariance, and the z range, of the finite points.
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d outer = Eigen::Matrix2d::Zero();
  float z_min = std::numeric_limits<float>::infinity();
  float z_max = -std::numeric_limits<float>::infinity();
  std::size_t count = 0;
  for (const uint32_t i : indices) {
    if (i >= cloud.size()) {
      throw std::out_of_range("FitRegion: index " + std::to_string(i) + " is past the cloud of " +
                              std::to_string(cloud.size()) + " points");
    }
    const msgs::Point& p = cloud[i];
    if (!IsFinite(p)) continue;
    const Eigen::Vector2d xy(p.x, p.y);
    sum += xy;
    outer += xy * xy.transpose();
    z_min = std::min(z_min, p.z);
    z_max = std::max(z_max, p.z);
    ++count;
  }
  if (count == 0) return false;
  const Eigen::Vector2d mean = sum / static_cast<double>(count);
  const Eigen::Matrix2d cov = outer / static_cast<double>(count) - mean * mean.transpose();

  // Major axis of the 2x2 covariance in closed form: tan(2θ) = 2 σxy / (σxx − σyy).
  const double yaw = 0.5 * std::atan2(2.0 * cov(0, 1), cov(0, 0) - cov(1, 1));
  const double c = std::cos(yaw);
  const double s = std::sin(yaw);
  double u_lo = std::numeric_limits<double>::infinity();
  double u_hi = -u_lo;
  double v_lo = u_lo;
  double v_hi = -u_lo;
  for (const uint32_t i : indices) {
    const msgs::Point& p = cloud[i];
    if (!IsFinite(p)) continue;
    const double dx = p.x - mean.x();
    const double dy = p.y - mean.y();
    const double u = c * dx + s * dy;
    const double v = c * dy - s * dx;
    u_lo = std::min(u_lo, u);
    u_hi = std::max(u_hi, u);
    v_lo = std::min(v_lo, v);
    v_hi = std::max(v_hi, v);
  }
  const double u_mid = 0.5 * (u_lo + u_hi);
  const double v_mid = 0.5 * (v_lo + v_hi);
  region->center =
      Eigen::Vector2d(mean.x() + c * u_mid - s * v_mid, mean.y() + s * u_mid + c * v_mid)
          .cast<float>();
  // Padded by 0.1 mm so that float rounding in RemoveHumans never leaves out a point on
  // the boundary.
  constexpr double kPad = 1e-4;
  region->half_extent =
      Eigen::Vector2d(0.5 * (u_hi - u_lo) + kPad, 0.5 * (v_hi - v_lo) + kPad).cast<float>();
  region->yaw = static_cast<float>(yaw);
  region->z_min = z_min;
  region->z_max = z_max;
  return true;
}

std::vector<PersonRegion> RegionsFromTracks(std::span<const Track> tracks,
                                            std::span<const Observation> observations,
                                            std::span<const msgs::Point> cloud,
                                            const Clusters& clusters,
                                            const HumanRemoverConfig& config) {
  if (const std::string error = Validate(config); !error.empty()) {
    throw std::invalid_argument("HumanRemoverConfig: " + error);
  }
  std::vector<PersonRegion> regions;
  for (const Track& track : tracks) {
    if (!track.is_person && !(track.person_score >= config.min_score)) continue;
    PersonRegion region;
    region.track_id = track.id;
    bool fitted = false;
    if (track.observation >= 0) {
      const auto j = static_cast<std::size_t>(track.observation);
      if (j >= observations.size()) {
        throw std::invalid_argument("RegionsFromTracks: track " + std::to_string(track.id) +
                                    " has observation " + std::to_string(j) + " of " +
                                    std::to_string(observations.size()));
      }
      const uint32_t k = observations[j].cluster;
      if (k >= clusters.size()) {
        throw std::invalid_argument("RegionsFromTracks: observations[" + std::to_string(j) +
                                    "].cluster = " + std::to_string(k) + " of " +
                                    std::to_string(clusters.size()) + " clusters");
      }
      fitted = FitRegion(cloud, clusters[k], &region);
    }
    if (!fitted) {
      if (!config.remove_coasting || !track.centroid_sensor.allFinite()) continue;
      // The predicted centroid with the track's size, grown with its position uncertainty
      // (the largest eigenvalue of the x–y covariance).
      const Eigen::Matrix2d pos = track.covariance.topLeftCorner<2, 2>();
      const double var = 0.5 * (pos.trace() + std::sqrt(std::pow(pos(0, 0) - pos(1, 1), 2) +
                                                        4.0 * pos(0, 1) * pos(0, 1)));
      const float growth =
          std::min(config.max_coast_growth,
                   config.coast_sigma_scale * static_cast<float>(std::sqrt(std::max(var, 0.0))));
      const float half = 0.5f * std::max(track.size.x(), track.size.y()) + growth;
      region.center = track.centroid_sensor.head<2>();
      region.half_extent.setConstant(half);
      region.yaw = 0.f;
      region.z_min = track.centroid_sensor.z() - 0.5f * track.size.z();
      region.z_max = track.centroid_sensor.z() + 0.5f * track.size.z();
    }
    regions.push_back(region);
  }
  return regions;
}

void RemoveHumans(std::span<const msgs::Point> cloud, std::span<const PersonRegion> regions,
                  const HumanRemoverConfig& config, RemovalResult* out) {
  if (const std::string error = Validate(config); !error.empty()) {
    throw std::invalid_argument("HumanRemoverConfig: " + error);
  }
  if (cloud.size() >= std::numeric_limits<uint32_t>::max()) {
    throw std::length_error("RemoveHumans: more than 2^32 - 1 points");
  }
  for (std::size_t i = 0; i < regions.size(); ++i) CheckRegion(regions[i], i);
  const auto num_points = static_cast<uint32_t>(cloud.size());
  out->kept.clear();
  out->removed.clear();
  if (regions.empty()) {
    out->kept.resize(num_points);
    for (uint32_t i = 0; i < num_points; ++i) out->kept[i] = i;
    return;
  }

  // The boxes with their margins, and their x–y bounding squares.
  std::vector<Box> boxes(regions.size());
  std::vector<Eigen::Vector4f> bounds(regions.size());  // x_lo y_lo x_hi y_hi
  Eigen::Vector4f all(
      std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
      -std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity());
  for (std::size_t r = 0; r < regions.size(); ++r) {
    const PersonRegion& region = regions[r];
    Box& b = boxes[r];
    b.cx = region.center.x();
    b.cy = region.center.y();
    b.c = std::cos(region.yaw);
    b.s = std::sin(region.yaw);
    b.hx = region.half_extent.x() + config.margin;
    b.hy = region.half_extent.y() + config.margin;
    b.z_lo = region.z_min - config.margin_below;
    b.z_hi = region.z_max + config.margin_above;
    // A little slack so that rounding in the rotated test never puts a point of the box
    // outside its square.
    const float ex = std::abs(b.c) * b.hx + std::abs(b.s) * b.hy + 1e-4f;
    const float ey = std::abs(b.s) * b.hx + std::abs(b.c) * b.hy + 1e-4f;
    bounds[r] = Eigen::Vector4f(b.cx - ex, b.cy - ey, b.cx + ex, b.cy + ey);
    all.head<2>() = all.head<2>().cwiseMin(bounds[r].head<2>());
    all.tail<2>() = all.tail<2>().cwiseMax(bounds[r].tail<2>());
  }

  // Bucket the regions by the grid cells their squares touch (compressed rows).
  const float x0 = all[0];
  const float y0 = all[1];
  const float cell = std::max(kMinCell, std::max(all[2] - x0, all[3] - y0) / kGridSide);
  const float inv_cell = 1.f / cell;
  const int nx = std::min(kGridSide, static_cast<int>((all[2] - x0) * inv_cell) + 1);
  const int ny = std::min(kGridSide, static_cast<int>((all[3] - y0) * inv_cell) + 1);
  auto cell_x = [&](float x) { return std::min(nx - 1, static_cast<int>((x - x0) * inv_cell)); };
  auto cell_y = [&](float y) { return std::min(ny - 1, static_cast<int>((y - y0) * inv_cell)); };
  std::vector<uint32_t> offsets(static_cast<std::size_t>(nx * ny) + 1, 0);
  std::vector<uint32_t> entries;
  {
    std::vector<std::array<int, 4>> span(regions.size());
    for (std::size_t r = 0; r < regions.size(); ++r) {
      span[r] = {cell_x(bounds[r][0]), cell_y(bounds[r][1]), cell_x(bounds[r][2]),
                 cell_y(bounds[r][3])};
      for (int iy = span[r][1]; iy <= span[r][3]; ++iy) {
        for (int ix = span[r][0]; ix <= span[r][2]; ++ix) ++offsets[iy * nx + ix + 1];
      }
    }
    for (std::size_t c = 1; c < offsets.size(); ++c) offsets[c] += offsets[c - 1];
    entries.resize(offsets.back());
    std::vector<uint32_t> next(offsets.begin(), offsets.end() - 1);
    for (std::size_t r = 0; r < regions.size(); ++r) {
      for (int iy = span[r][1]; iy <= span[r][3]; ++iy) {
        for (int ix = span[r][0]; ix <= span[r][2]; ++ix) {
          entries[next[iy * nx + ix]++] = static_cast<uint32_t>(r);
        }
      }
    }
  }

  out->kept.reserve(num_points);
  for (uint32_t i = 0; i < num_points; ++i) {
    const msgs::Point& p = cloud[i];
    bool inside = false;
    // Written so that NaN coordinates fail the test and are kept.
    if (p.x >= x0 && p.x <= all[2] && p.y >= y0 && p.y <= all[3]) {
      const int c = cell_y(p.y) * nx + cell_x(p.x);
      for (uint32_t e = offsets[c]; e < offsets[c + 1]; ++e) {
        if (boxes[entries[e]].Contains(p.x, p.y, p.z)) {
          inside = true;
          break;
        }
      }
    }
    (inside ? out->removed : out->kept).push_back(i);
  }
}

RemovalResult RemoveHumans(std::span<const msgs::Point> cloud,
                           std::span<const PersonRegion> regions,
                           const HumanRemoverConfig& config) {
  RemovalResult result;
  RemoveHumans(cloud, regions, config, &result);
  return result;
}

}  // namespace navgraph::perception
