#pragma once

// Position by matching the LIDAR's walls against the digital map (paper Sec. 3.2, Eq. 1).
// The wall points within 30 m, turned by the current heading and placed at the predicted
// position, are drawn at the model image's resolution: the query image. Every offset
// (u, v) within the search window w around the prediction is scored
//
//     score(u, v) = A · Qfit / Qplot + B · (1 − (d / w)²)                      (Eq. 1)
//
// with Qplot the query's wall pixels, Qfit those that fall on (within a tolerance of) a
// model wall — counted through the model's distance transform — and d the offset's
// length. Each query pixel counts 1 − D / tolerance for a model wall at distance D within
// the tolerance (a graded count: a plain count is flat over ±tolerance, and the prior's
// term would then pull the best offset toward the prediction by up to the tolerance). The best
// offset is the position correction; its covariance comes from the shape of the score surface
// around it (a long street gives a long ellipse along it). A second peak nearly as high elsewhere
// makes the match ambiguous: it is refused.

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "digital_map/model_image.hpp"

namespace navgraph::localization {

struct WallMatcherConfig {
  // Wall points farther than this from the sensor are left out [m].
  double max_range = 30.0;
  // The search window: offsets within ±search of the prediction on each axis [m] (w).
  double search = 5.0;
  // A query pixel fits when the model's nearest wall is within this [m].
  double fit_tolerance = 0.5;
  // Eq. 1's weights of the fit (A) and of the closeness to the prediction (B).
  double weight_fit = 1.0;
  double weight_prior = 0.1;
  // Fewer query pixels than this: no match (a road without walls).
  int min_query_pixels = 40;
  // The best offset must fit at least this share of the query (Qfit / Qplot).
  double min_fit = 0.4;
  // Another local maximum at least `ambiguity_distance` away scoring at least this
  // share of the best makes the match ambiguous.
  double ambiguity_ratio = 0.9;
  double ambiguity_distance = 1.5;
  // The score surface's temperature for the covariance: offsets weigh
  // exp((score − best) / temperature).
  double temperature = 0.02;
};

std::string Validate(const WallMatcherConfig& config);

struct WallMatch {
  bool valid = false;
  std::string reason;  // why not, when not valid
  // To add to the predicted position [m], and its covariance [m²].
  Eigen::Vector2d correction = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  double score = 0.0;         // Eq. 1 at the best offset
  double fit = 0.0;           // Qfit / Qplot there (graded)
  double second_score = 0.0;  // the best other local maximum, 0 if none
  int query_pixels = 0;       // Qplot
};

// Matches wall points (x, y in the sensor frame, metres) at the predicted pose (position in
// the model image's frame, heading) against the model image. Throws std::invalid_argument
// for an invalid config.
WallMatch MatchWalls(std::span<const Eigen::Vector2d> wall_points,
                     const Eigen::Vector2d& predicted_position, double predicted_heading,
                     const digital_map::ModelImage& model, const WallMatcherConfig& config);

// The query image's pixels: the wall points turned, placed and binned, each pixel once,
// as (u, v) of the model image (pixels off the image included).
std::vector<Eigen::Vector2i> QueryPixels(std::span<const Eigen::Vector2d> wall_points,
                                         const Eigen::Vector2d& position, double heading,
                                         const digital_map::ModelImage& model, double max_range);

}  // namespace navgraph::localization
