#include "digital_map/map_errors.hpp"

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <stdexcept>

#include "digital_map/geometry.hpp"
#include "navgraph/base/random.hpp"
#include "navgraph/base/violation.hpp"

namespace navgraph::digital_map {
namespace {

// One stream per building and purpose, so that adding a building or a kind of error does
// not move the draws of another.
std::mt19937_64 Stream(uint64_t seed, size_t building, uint64_t purpose) {
  return std::mt19937_64(base::SplitMix64(base::SplitMix64(seed ^ (purpose << 56)) + building));
}

enum Purpose : uint64_t { kPresence = 1, kPose = 2 };

Ring Moved(const Ring& ring, const Eigen::Vector2d& pivot, double angle,
           const Eigen::Vector2d& offset) {
  const double c = std::cos(angle), s = std::sin(angle);
  Ring out;
  out.reserve(ring.size());
  for (const Eigen::Vector2d& p : ring) {
    const Eigen::Vector2d d = p - pivot;
    out.push_back(pivot + Eigen::Vector2d(c * d.x() - s * d.y(), s * d.x() + c * d.y()) + offset);
  }
  return out;
}

}  // namespace

MapErrorConfig ExactMap() { return {}; }

MapErrorConfig RealisticMap() {
  MapErrorConfig c;
  c.offset_sigma = 0.5;
  c.rotation_sigma_deg = 1.0;
  c.simplify = 0.5;
  c.missing_share = 0.10;
  c.gone_share = 0.05;
  return c;
}

std::string Validate(const MapErrorConfig& c) {
  std::ostringstream errors;
  auto non_negative = [&](const char* name, double v) {
    if (!(std::isfinite(v) && v >= 0.0))
      base::AddViolation(errors, name, v, std::string(name) + " >= 0");
  };
  non_negative("offset_sigma", c.offset_sigma);
  non_negative("rotation_sigma_deg", c.rotation_sigma_deg);
  non_negative("simplify", c.simplify);
  auto share = [&](const char* name, double v) {
    if (!(v >= 0.0 && v <= 1.0))
      base::AddViolation(errors, name, v, std::string("0 <= ") + name + " <= 1");
  };
  share("missing_share", c.missing_share);
  share("gone_share", c.gone_share);
  if (c.missing_share + c.gone_share > 1.0)
    base::AddViolation(errors, "missing_share + gone_share", c.missing_share + c.gone_share,
                       "missing_share + gone_share <= 1");
  return errors.str();
}

Ring SimplifyRing(const Ring& ring, double tolerance) {
  if (tolerance <= 0.0 || ring.size() <= 3) return ring;
  // approxPolyDP in float: relative to the first vertex, so that city-scale coordinates
  // keep their centimetres.
  const Eigen::Vector2d o = ring.front();
  std::vector<cv::Point2f> in;
  in.reserve(ring.size());
  for (const Eigen::Vector2d& p : ring) in.emplace_back(float(p.x() - o.x()), float(p.y() - o.y()));
  std::vector<cv::Point2f> out;
  cv::approxPolyDP(in, out, tolerance, /*closed=*/true);
  if (out.size() < 3) return ring;
  // Back to the input's own vertices (approxPolyDP returns a subset of them) in double.
  Ring simplified;
  simplified.reserve(out.size());
  size_t k = 0;
  for (const cv::Point2f& q : out) {
    while (k < in.size() && (in[k].x != q.x || in[k].y != q.y)) ++k;
    if (k == in.size()) return ring;  // not a subset after all: keep the outline
    simplified.push_back(ring[k]);
  }
  if (std::abs(SignedArea(simplified)) < 1e-9) return ring;
  return simplified;
}

MapWithErrors ApplyMapErrors(const DigitalMap& truth, const MapErrorConfig& config) {
  if (const std::string e = Validate(config); !e.empty()) throw std::invalid_argument(e);
  MapWithErrors out;
  out.map = truth;
  out.map.buildings.clear();
  const double rotation_sigma = config.rotation_sigma_deg * std::numbers::pi / 180.0;
  for (size_t i = 0; i < truth.buildings.size(); ++i) {
    // One uniform draw says which of missing / gone / kept the building is.
    std::mt19937_64 presence = Stream(config.seed, i, kPresence);
    const double u = base::Uniform01(presence);
    if (u < config.missing_share) {
      out.missing.push_back(i);
      continue;
    }
    if (u < config.missing_share + config.gone_share) out.gone.push_back(i);
    MapBuilding b = truth.buildings[i];
    std::mt19937_64 pose = Stream(config.seed, i, kPose);
    const Eigen::Vector2d offset(base::Normal(pose, 0.0, config.offset_sigma),
                                 base::Normal(pose, 0.0, config.offset_sigma));
    const double angle = base::Normal(pose, 0.0, rotation_sigma);
    if (offset != Eigen::Vector2d::Zero() || angle != 0.0) {
      const Eigen::Vector2d pivot = Centroid(b.outer);
      b.outer = Moved(b.outer, pivot, angle, offset);
      for (Ring& hole : b.holes) hole = Moved(hole, pivot, angle, offset);
    }
    b.outer = SimplifyRing(b.outer, config.simplify);
    for (Ring& hole : b.holes) hole = SimplifyRing(hole, config.simplify);
    out.map.buildings.push_back(std::move(b));
  }
  return out;
}

}  // namespace navgraph::digital_map
