#pragma once

// The model image of paper Sec. 3.2: the digital map's walls drawn at the map's resolution
// (0.238 m per pixel in the paper), and its distance transform, against which the wall
// matcher scores the LIDAR's query image (Eq. 1: Qfit counts the query's wall pixels that
// fall within a tolerance of a model wall). OpenCV draws and transforms, inside the .cpp.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "digital_map/digital_map.hpp"

namespace navgraph::digital_map {

struct ModelImageConfig {
  // Edge of a pixel [m] (paper Sec. 3.2: 0.238).
  double resolution = 0.238;
  // Added around the map's bounds [m], so that a query image (walls within 30 m of the
  // robot) near the edge of the map still lies on the image.
  double margin = 40.0;
  // Larger images are refused (a city at 0.238 m is 10^8 pixels per 2.4 km square, 5 bytes
  // each): give the map a box.
  int64_t max_pixels = 100'000'000;
};

// "" or one line per violated constraint.
std::string Validate(const ModelImageConfig& config);

// Pixel (u, v) covers x in [origin.x + u·r, origin.x + (u+1)·r) and y likewise in v: v grows
// with y (north), unlike the rows of an image file.
class ModelImage {
 public:
  ModelImage() = default;
  // From a wall mask (non-zero = wall), row v = 0 at the south edge; computes the distance
  // transform. Throws std::invalid_argument when the sizes disagree or are not positive.
  ModelImage(std::vector<uint8_t> walls, int width, int height, double resolution,
             const Eigen::Vector2d& origin);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return resolution_; }
  const Eigen::Vector2d& origin() const { return origin_; }

  bool Contains(int u, int v) const { return u >= 0 && v >= 0 && u < width_ && v < height_; }
  bool IsWall(int u, int v) const { return walls_[Index(u, v)] != 0; }
  // [m] from the pixel's centre to the nearest wall pixel's centre; 0 on a wall, +inf in
  // an image without walls.
  float Distance(int u, int v) const { return distance_[Index(u, v)]; }

  // The pixel holding a metric position, none outside the image.
  std::optional<Eigen::Vector2i> PixelOf(const Eigen::Vector2d& xy) const;
  Eigen::Vector2d CenterOf(int u, int v) const {
    return origin_ + resolution_ * Eigen::Vector2d(u + 0.5, v + 0.5);
  }
  // Distance() of the pixel holding xy; +inf outside the image.
  float DistanceAt(const Eigen::Vector2d& xy) const;

  size_t wall_pixels() const { return wall_pixels_; }
  // Row-major, v * width + u.
  const std::vector<uint8_t>& walls() const { return walls_; }
  const std::vector<float>& distances() const { return distance_; }

 private:
  size_t Index(int u, int v) const {
    return static_cast<size_t>(v) * static_cast<size_t>(width_) + static_cast<size_t>(u);
  }

  int width_ = 0;
  int height_ = 0;
  double resolution_ = 0.0;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  std::vector<uint8_t> walls_;
  std::vector<float> distance_;
  size_t wall_pixels_ = 0;
};

// Draws every building's outline (outer rings and courtyards) over the map's bounds plus
// the margin. Throws std::invalid_argument for an invalid config or an image beyond
// max_pixels (naming its size).
ModelImage RasterizeWalls(const DigitalMap& map, const ModelImageConfig& config = {});

}  // namespace navgraph::digital_map
