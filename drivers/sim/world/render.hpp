#pragma once

// A top-down picture of a world (PNG, north up), with optional overlays: the planned route,
// pedestrian and car tracks and the robot's trajectory. For documentation and for looking
// at a generated world; OpenCV stays inside render.cpp.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/world/world.hpp"

namespace navgraph::sim {

struct RenderOptions {
  double pixels_per_metre = 2.0;       // image scale; the picture covers [min, max] of the world
  std::vector<Eigen::Vector2d> route;  // red polyline
  std::vector<std::vector<Eigen::Vector2d>> pedestrian_tracks;  // blue polylines
  std::vector<std::vector<Eigen::Vector2d>> car_tracks;         // orange polylines
  std::vector<Eigen::Vector2d> trajectory;                      // the robot's, magenta
  std::string title;                                            // top left
  bool lane_markings = true;                                    // dashed lane lines
};

// The colours of the picture (RGB), for readers of the image.
struct Rgb {
  uint8_t r, g, b;
};
inline constexpr Rgb kGroundColour{214, 212, 206};
inline constexpr Rgb kCarriagewayColour{82, 84, 88};
inline constexpr Rgb kSidewalkColour{176, 176, 172};
inline constexpr Rgb kGrassColour{122, 176, 96};
inline constexpr Rgb kGravelColour{205, 184, 142};
inline constexpr Rgb kPavingColour{226, 211, 178};
inline constexpr Rgb kCrossingColour{245, 245, 245};
inline constexpr Rgb kBuildingColour{128, 116, 108};
inline constexpr Rgb kBuildingOutlineColour{60, 52, 48};

// Writes the picture: (round((max - min) * pixels_per_metre)) pixels, pixel (0, 0) at the
// world's (min.x, max.y). Throws std::invalid_argument for bad options or empty bounds
// and std::runtime_error naming png_path when the file cannot be written.
void RenderTopDown(const WorldDescription& world, const RenderOptions& options,
                   const std::string& png_path);

}  // namespace navgraph::sim
