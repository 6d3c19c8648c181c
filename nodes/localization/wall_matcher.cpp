#include "localization/wall_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/violation.hpp"

namespace navgraph::localization {

std::string Validate(const WallMatcherConfig& c) {
  std::ostringstream e;
  if (!(c.max_range > 0.0)) base::AddViolation(e, "max_range", c.max_range, "max_range > 0");
  if (!(c.search > 0.0)) base::AddViolation(e, "search", c.search, "search > 0");
  if (!(c.fit_tolerance >= 0.0))
    base::AddViolation(e, "fit_tolerance", c.fit_tolerance, "fit_tolerance >= 0");
  if (!(c.weight_fit > 0.0)) base::AddViolation(e, "weight_fit", c.weight_fit, "weight_fit > 0");
  if (!(c.weight_prior >= 0.0))
    base::AddViolation(e, "weight_prior", c.weight_prior, "weight_prior >= 0");
  if (c.min_query_pixels < 1)
    base::AddViolation(e, "min_query_pixels", c.min_query_pixels, "min_query_pixels >= 1");
  if (!(c.min_fit >= 0.0 && c.min_fit <= 1.0))
    base::AddViolation(e, "min_fit", c.min_fit, "0 <= min_fit <= 1");
  if (!(c.ambiguity_ratio > 0.0 && c.ambiguity_ratio <= 1.0))
    base::AddViolation(e, "ambiguity_ratio", c.ambiguity_ratio, "0 < ambiguity_ratio <= 1");
  if (!(c.ambiguity_distance >= 0.0))
    base::AddViolation(e, "ambiguity_distance", c.ambiguity_distance, "ambiguity_distance >= 0");
  if (!(c.temperature > 0.0))
    base::AddViolation(e, "temperature", c.temperature, "temperature > 0");
  return e.str();
}

std::vector<Eigen::Vector2i> QueryPixels(std::span<const Eigen::Vector2d> wall_points,
                                         const Eigen::Vector2d& position, double heading,
                                         const digital_map::ModelImage& model, double max_range) {
  const double c = std::cos(heading), s = std::sin(heading);
  const double inv = 1.0 / model.resolution();
  std::vector<Eigen::Vector2i> pixels;
  pixels.reserve(wall_points.size());
  for (const Eigen::Vector2d& p : wall_points) {
    if (!p.allFinite() || p.squaredNorm() > max_range * max_range) continue;
    const Eigen::Vector2d w =
        position + Eigen::Vector2d(c * p.x() - s * p.y(), s * p.x() + c * p.y());
    const Eigen::Vector2d q = (w - model.origin()) * inv;
    pixels.emplace_back(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())));
  }
  std::sort(pixels.begin(), pixels.end(), [](const Eigen::Vector2i& a, const Eigen::Vector2i& b) {
    return a.y() != b.y() ? a.y() < b.y() : a.x() < b.x();
  });
  pixels.erase(std::unique(pixels.begin(), pixels.end()), pixels.end());
  return pixels;
}

WallMatch MatchWalls(std::span<const Eigen::Vector2d> wall_points,
                     const Eigen::Vector2d& predicted_position, double predicted_heading,
                     const digital_map::ModelImage& model, const WallMatcherConfig& config) {
  if (const std::string e = Validate(config); !e.empty()) throw std::invalid_argument(e);
  WallMatch out;
  const std::vector<Eigen::Vector2i> query =
      QueryPixels(wall_points, predicted_position, predicted_heading, model, config.max_range);
  out.query_pixels = static_cast<int>(query.size());
  if (out.query_pixels < config.min_query_pixels) {
    out.reason = "too few wall pixels in range (" + std::to_string(out.query_pixels) + " < " +
                 std::to_string(config.min_query_pixels) + ")";
    return out;
  }
  const double r = model.resolution();
  const int half = std::max(1, static_cast<int>(std::ceil(config.search / r)));
  const int side = 2 * half + 1;
  const float tolerance = static_cast<float>(config.fit_tolerance);
  const float inverse_tolerance = tolerance > 0.0f ? 1.0f / tolerance : 0.0f;
  // Qfit for every offset: each query pixel votes for the offsets that put it on or near
  // a wall, 1 − D / tolerance (1 on the wall itself when the tolerance is 0).
  std::vector<float> fit(static_cast<size_t>(side) * side, 0.0f);
  for (const Eigen::Vector2i& q : query) {
    for (int dv = -half; dv <= half; ++dv) {
      const int v = q.y() + dv;
      if (v < 0 || v >= model.height()) continue;
      float* row = &fit[static_cast<size_t>(dv + half) * side];
      for (int du = -half; du <= half; ++du) {
        const int u = q.x() + du;
        if (u < 0 || u >= model.width()) continue;
        const float d = model.Distance(u, v);
        if (d <= tolerance)
          row[du + half] += tolerance > 0.0f ? 1.0f - d * inverse_tolerance : 1.0f;
      }
    }
  }
  const double w = config.search;
  const double qplot = static_cast<double>(query.size());
  std::vector<double> score(fit.size());
  for (int dv = -half; dv <= half; ++dv) {
    for (int du = -half; du <= half; ++du) {
      const double d2 = (du * du + dv * dv) * r * r;
      const size_t i = static_cast<size_t>(dv + half) * side + (du + half);
      score[i] =
          config.weight_fit * fit[i] / qplot + config.weight_prior * (1.0 - d2 / (w * w));  // Eq. 1
    }
  }
  const size_t best =
      static_cast<size_t>(std::max_element(score.begin(), score.end()) - score.begin());
  const int bu = static_cast<int>(best % side) - half, bv = static_cast<int>(best / side) - half;
  out.score = score[best];
  out.fit = fit[best] / qplot;
  out.correction = Eigen::Vector2d(bu * r, bv * r);
  // The best other local maximum far enough from the best.
  for (int dv = -half; dv <= half; ++dv) {
    for (int du = -half; du <= half; ++du) {
      const size_t i = static_cast<size_t>(dv + half) * side + (du + half);
      if (i == best || std::hypot(du - bu, dv - bv) * r < config.ambiguity_distance) continue;
      bool maximum = true;
      for (int ev = -1; ev <= 1 && maximum; ++ev)
        for (int eu = -1; eu <= 1 && maximum; ++eu) {
          const int u = du + eu, v = dv + ev;
          if ((eu || ev) && u >= -half && u <= half && v >= -half && v <= half &&
              score[static_cast<size_t>(v + half) * side + (u + half)] > score[i])
            maximum = false;
        }
      if (maximum) out.second_score = std::max(out.second_score, score[i]);
    }
  }
  // The covariance of the offsets weighted by exp((score − best) / T), plus a pixel's own.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
  double total = 0.0;
  for (int dv = -half; dv <= half; ++dv) {
    for (int du = -half; du <= half; ++du) {
      const double weight =
          std::exp((score[static_cast<size_t>(dv + half) * side + (du + half)] - out.score) /
                   config.temperature);
      const Eigen::Vector2d o(du * r, dv * r);
      mean += weight * o;
      second += weight * o * o.transpose();
      total += weight;
    }
  }
  mean /= total;
  out.covariance =
      second / total - mean * mean.transpose() + Eigen::Matrix2d::Identity() * (r * r / 12.0);
  if (out.fit < config.min_fit) {
    std::ostringstream why;
    why << "the walls do not match the map: " << out.fit * 100 << " % of " << query.size()
        << " wall pixels fit at best";
    out.reason = why.str();
    return out;
  }
  if (out.second_score >= config.ambiguity_ratio * out.score) {
    std::ostringstream why;
    why << "ambiguous: a second peak scores " << out.second_score << " against " << out.score;
    out.reason = why.str();
    return out;
  }
  out.valid = true;
  return out;
}

}  // namespace navgraph::localization
