#include "digital_map/model_image.hpp"

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "navgraph/base/violation.hpp"

namespace navgraph::digital_map {
namespace {

// Sub-pixel lines: cv::line takes fixed-point coordinates with this many fractional bits.
constexpr int kShift = 4;

cv::Point FixedPoint(const Eigen::Vector2d& xy, const Eigen::Vector2d& origin, double resolution) {
  const Eigen::Vector2d p = (xy - origin) / resolution * double(1 << kShift);
  // A pixel's centre is at (u + 0.5, v + 0.5) in metres / resolution; cv::line's pixel u
  // is centred on the integer u.
  const double half = 0.5 * double(1 << kShift);
  return {static_cast<int>(std::lround(p.x() - half)), static_cast<int>(std::lround(p.y() - half))};
}

void DrawRing(cv::Mat& image, const Ring& ring, const Eigen::Vector2d& origin, double resolution) {
  for (size_t i = 0, n = ring.size(); i < n; ++i) {
    cv::line(image, FixedPoint(ring[i], origin, resolution),
             FixedPoint(ring[(i + 1) % n], origin, resolution), cv::Scalar(255), 1, cv::LINE_8,
             kShift);
  }
}

}  // namespace

std::string Validate(const ModelImageConfig& config) {
  std::ostringstream errors;
  if (!(std::isfinite(config.resolution) && config.resolution > 0.0))
    base::AddViolation(errors, "resolution", config.resolution, "resolution > 0");
  if (!(std::isfinite(config.margin) && config.margin >= 0.0))
    base::AddViolation(errors, "margin", config.margin, "margin >= 0");
  if (config.max_pixels < 1)
    base::AddViolation(errors, "max_pixels", config.max_pixels, "max_pixels >= 1");
  return errors.str();
}

ModelImage::ModelImage(std::vector<uint8_t> walls, int width, int height, double resolution,
                       const Eigen::Vector2d& origin)
    : width_(width),
      height_(height),
      resolution_(resolution),
      origin_(origin),
      walls_(std::move(walls)) {
  if (width <= 0 || height <= 0 || !(resolution > 0.0) ||
      walls_.size() != static_cast<size_t>(width) * static_cast<size_t>(height)) {
    throw std::invalid_argument("ModelImage: " + std::to_string(walls_.size()) + " pixels for a " +
                                std::to_string(width) + " x " + std::to_string(height) +
                                " image at " + std::to_string(resolution) + " m");
  }
  for (uint8_t& w : walls_) {
    w = w != 0 ? 255 : 0;
    wall_pixels_ += w != 0;
  }
  distance_.assign(walls_.size(), std::numeric_limits<float>::infinity());
  if (wall_pixels_ == 0) return;
  // distanceTransform measures to the nearest zero pixel: walls are the zeros.
  cv::Mat free(height_, width_, CV_8U);
  const cv::Mat walls_view(height_, width_, CV_8U, walls_.data());
  cv::compare(walls_view, 0, free, cv::CMP_EQ);
  cv::Mat distance(height_, width_, CV_32F, distance_.data());
  cv::distanceTransform(free, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  distance *= static_cast<float>(resolution_);
}

std::optional<Eigen::Vector2i> ModelImage::PixelOf(const Eigen::Vector2d& xy) const {
  const Eigen::Vector2d p = (xy - origin_) / resolution_;
  if (!(p.x() >= 0.0 && p.y() >= 0.0 && p.x() < width_ && p.y() < height_)) return std::nullopt;
  return Eigen::Vector2i(static_cast<int>(p.x()), static_cast<int>(p.y()));
}

float ModelImage::DistanceAt(const Eigen::Vector2d& xy) const {
  const auto p = PixelOf(xy);
  return p ? Distance(p->x(), p->y()) : std::numeric_limits<float>::infinity();
}

ModelImage RasterizeWalls(const DigitalMap& map, const ModelImageConfig& config) {
  if (const std::string e = Validate(config); !e.empty()) throw std::invalid_argument(e);
  const Eigen::Vector2d origin = map.min - Eigen::Vector2d::Constant(config.margin);
  const Eigen::Vector2d size = map.max - map.min + Eigen::Vector2d::Constant(2 * config.margin);
  const double w = std::ceil(size.x() / config.resolution);
  const double h = std::ceil(size.y() / config.resolution);
  if (!(w >= 1 && h >= 1) || w * h > static_cast<double>(config.max_pixels)) {
    std::ostringstream m;
    m << "RasterizeWalls: the model image of '" << map.source << "' would be " << w << " x " << h
      << " pixels (" << size.x() << " m x " << size.y() << " m at " << config.resolution
      << " m), beyond max_pixels = " << config.max_pixels << ": give the map a bbox";
    throw std::invalid_argument(m.str());
  }
  const int width = static_cast<int>(w), height = static_cast<int>(h);
  std::vector<uint8_t> walls(static_cast<size_t>(width) * static_cast<size_t>(height), 0);
  cv::Mat image(height, width, CV_8U, walls.data());
  for (const MapBuilding& b : map.buildings) {
    DrawRing(image, b.outer, origin, config.resolution);
    for (const Ring& hole : b.holes) DrawRing(image, hole, origin, config.resolution);
  }
  return ModelImage(std::move(walls), width, height, config.resolution, origin);
}

}  // namespace navgraph::digital_map
