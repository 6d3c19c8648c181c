#include "perception/human_candidates.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "navgraph/base/violation.hpp"

namespace navgraph::perception {

ClusterShape DescribeCluster(std::span<const msgs::Point> points,
                             std::span<const uint32_t> cluster) {
  ClusterShape s;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(INFINITY), hi = -lo;
  for (uint32_t i : cluster) {
    const msgs::Point& p = points[i];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) continue;
    const Eigen::Vector3f v(p.x, p.y, p.z);
    sum += v.cast<double>();
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
    ++s.points;
  }
  if (s.points == 0) return s;
  const Eigen::Vector3d mean = sum / s.points;
  s.centroid = mean.cast<float>();
  s.min = lo;
  s.max = hi;
  s.range = std::hypot(s.centroid.x(), s.centroid.y());
  // Principal axis of the footprint, then the extents along it and across it.
  double sxx = 0, sxy = 0, syy = 0;
  for (uint32_t i : cluster) {
    const msgs::Point& p = points[i];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) continue;
    const double dx = p.x - mean.x(), dy = p.y - mean.y();
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  const double yaw = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const double c = std::cos(yaw), sn = std::sin(yaw);
  double a_lo = INFINITY, a_hi = -INFINITY, b_lo = INFINITY, b_hi = -INFINITY;
  for (uint32_t i : cluster) {
    const msgs::Point& p = points[i];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) continue;
    const double dx = p.x - mean.x(), dy = p.y - mean.y();
    const double a = c * dx + sn * dy, b = -sn * dx + c * dy;
    a_lo = std::min(a_lo, a);
    a_hi = std::max(a_hi, a);
    b_lo = std::min(b_lo, b);
    b_hi = std::max(b_hi, b);
  }
  s.length = static_cast<float>(a_hi - a_lo);
  s.width = static_cast<float>(b_hi - b_lo);
  s.yaw = static_cast<float>(yaw);
  if (s.width > s.length) {
    std::swap(s.width, s.length);
    s.yaw = static_cast<float>(yaw + M_PI / 2);
  }
  return s;
}

std::string Validate(const CandidateConfig& c) {
  std::ostringstream out;
  if (!(c.min_height >= 0.f))
    base::AddViolation(out, "min_height", c.min_height, "min_height >= 0");
  if (!(c.max_height > c.min_height))
    base::AddViolation(out, "max_height", c.max_height, "max_height > min_height");
  if (!(c.max_length > 0.f)) base::AddViolation(out, "max_length", c.max_length, "max_length > 0");
  if (!(c.max_width > 0.f)) base::AddViolation(out, "max_width", c.max_width, "max_width > 0");
  if (!(c.max_range > 0.f)) base::AddViolation(out, "max_range", c.max_range, "max_range > 0");
  if (!std::isfinite(c.ground_z))
    base::AddViolation(out, "ground_z", c.ground_z, "ground_z is finite");
  if (!(c.max_bottom_above_ground >= 0.f)) {
    base::AddViolation(out, "max_bottom_above_ground", c.max_bottom_above_ground,
                       "max_bottom_above_ground >= 0");
  }
  return out.str();
}

bool IsCandidate(const ClusterShape& s, const CandidateConfig& c) {
  const float height = s.max.z() - s.min.z();
  return s.points >= c.min_points && height >= c.min_height && height <= c.max_height &&
         s.length <= c.max_length && s.width <= c.max_width && s.range <= c.max_range &&
         s.min.z() - c.ground_z <= c.max_bottom_above_ground;
}

}  // namespace navgraph::perception
