#pragma once

// A top-down picture of a 3D map with trajectories (docs/mapping-eval.md): map points seen
// from above (x east to the right, y north up), coloured by height or intensity, the
// estimated trajectory in one colour and the true one in another, flagged points (e.g.
// pedestrian points left in the map) in red, a scale bar and a legend. `navgraph eval
// --png` writes it; the map builder (paper Sec. 5) uses the same function. OpenCV stays in
// map_render.cpp.
//
// Thread-compatible: the function keeps no state.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "io/tum.hpp"

namespace navgraph::mapping {

struct RenderConfig {
  using Rgb = std::array<uint8_t, 3>;
  enum class ColorBy { kHeight, kIntensity };
  float resolution = 0.f;  // [m/pixel]; 0 = the content fits max_size pixels
  int max_size = 2000;     // [pixels] of the longer side when resolution is 0; also a cap
  float margin = 5.f;      // [m] around the points and trajectories
  ColorBy color_by = ColorBy::kHeight;
  // The colour scale spans these quantiles of the values (heights or intensities), so a
  // few outliers (a ghost 30 m up) do not flatten it.
  float low_quantile = 0.02f;
  float high_quantile = 0.98f;
  Rgb background{255, 255, 255};
  Rgb estimate_color{30, 90, 230};  // blue
  Rgb truth_color{20, 160, 60};     // green
  Rgb flagged_color{230, 20, 20};   // red
  int trajectory_thickness = 2;     // [pixels]
  // A trajectory is drawn in pieces where consecutive poses are further apart in time than
  // this [s]: the runs of a merged map are not joined by a line.
  double max_time_gap = 60.0;
  int flagged_radius = 2;  // [pixels]
  std::string title;       // drawn top left when not empty
};

// "" if usable, else one "<field> = <value>. Violated constraint: <constraint>" per line.
std::string Validate(const RenderConfig& config);

// Optional per-point layers, index for index with the points (empty = not drawn / height).
struct RenderLayers {
  std::span<const float> intensity;   // needed for ColorBy::kIntensity
  std::span<const uint32_t> flagged;  // indices of points drawn in flagged_color
};

// Writes the PNG. Throws std::invalid_argument for an invalid config, layer sizes that do
// not match, or nothing to draw (no finite point or pose), and std::runtime_error naming
// the file when it cannot write.
void RenderMapTopDown(const std::filesystem::path& png, std::span<const Eigen::Vector3f> points,
                      std::span<const io::TrajectoryPoint> estimate,
                      std::span<const io::TrajectoryPoint> truth, const RenderConfig& config = {},
                      const RenderLayers& layers = {});

}  // namespace navgraph::mapping
