#pragma once

// A top-down picture of a localization run: the model image's walls (the digital map as
// the matcher sees it) with trajectories over it, cropped to the trajectories and written
// as a PNG (OpenCV inside the .cpp).

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "digital_map/model_image.hpp"

namespace navgraph::localization {

struct PicturePath {
  std::vector<Eigen::Vector2d> points;  // map frame [m]
  std::array<uint8_t, 3> rgb{0, 0, 0};
  std::string label;
  bool dots = false;  // draw each point as a dot (e.g. the accepted wall matches)
};

// Crops the model image to the paths' bounds plus `margin` [m], draws the walls grey on
// white and the paths over them with a legend, scales the picture to at most `max_side`
// pixels, and writes it whole (base::WriteFileAtomicallyByName). Throws std::runtime_error
// naming the file when it cannot.
void RenderLocalization(const std::filesystem::path& png, const digital_map::ModelImage& model,
                        const std::vector<PicturePath>& paths, const std::string& title,
                        double margin = 20.0, int max_side = 2000);

}  // namespace navgraph::localization
