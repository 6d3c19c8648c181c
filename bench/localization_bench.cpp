// The wall matcher of paper Sec. 3.2 (Eq. 1) next to OpenCV's matchTemplate, and the
// Gaussian-map azimuth (Sec. 3.1), on the real building geometry of Monaco's La Condamine
// (OpenStreetMap, docs/data.md): how often each finds the right offset, and how long it
// takes (docs/localization.md).
//
// Trials: street positions drawn at random (on the map's streets, ≥ 3 m from any
// building); the query is the walls within 30 m of the true pose (every 0.2 m, 2 cm
// noise), seen from a predicted pose off by a uniform error within ±3 m and a heading error
// within ±1°... the matchers search ±5 m. With --realistic the query comes from the true
// city and the model from the map through the realistic error model (offsets σ 0.5 m,
// rotation σ 1°, simplified, 10 % missing, 5 % gone). A match is right within 0.5 m.
//
//   build/bench/localization_bench [--trials 200] [--realistic] [--seed 1]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "digital_map/digital_map.hpp"
#include "digital_map/map_errors.hpp"
#include "digital_map/model_image.hpp"
#include "digital_map/walls.hpp"
#include "localization/gaussian_azimuth.hpp"
#include "localization/wall_matcher.hpp"

namespace {

using namespace navgraph;
using Clock = std::chrono::steady_clock;

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The walls within 30 m of the sensor, every `step` along and 0.5 m up (−1.5 … 6 m), with
// 2 cm noise, in the sensor frame.
std::vector<msgs::Point> Cloud(const digital_map::WallIndex& walls, const Eigen::Vector2d& at,
                               double heading, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 0.02);
  const double c = std::cos(-heading), s = std::sin(-heading);
  std::vector<msgs::Point> cloud;
  for (const digital_map::NearWall& w : walls.Near(at, 30.0)) {
    const Eigen::Vector2d a = w.segment->a, b = w.segment->b;
    // Only the walls that face the sensor are seen.
    if ((at - 0.5 * (a + b)).dot(w.segment->normal) <= 0.0) continue;
    const double length = (b - a).norm();
    for (double t = 0; t <= length; t += 0.2) {
      const Eigen::Vector2d p = a + (b - a) * (t / length) + noise(rng) * w.segment->normal;
      const Eigen::Vector2d d = p - at;
      if (d.norm() > 30.0) continue;
      for (double z = -1.5; z <= 6.0; z += 0.5) {
        msgs::Point q;
        q.x = static_cast<float>(c * d.x() - s * d.y());
        q.y = static_cast<float>(s * d.x() + c * d.y());
        q.z = static_cast<float>(z);
        cloud.push_back(q);
      }
    }
  }
  return cloud;
}

// matchTemplate's answer: the query image (its pixels' box) slid over the model image's
// window of ±search around the prediction, TM_CCORR_NORMED on the wall masks.
Eigen::Vector2d MatchTemplate(const std::vector<Eigen::Vector2i>& query,
                              const digital_map::ModelImage& model, double search) {
  int u0 = INT32_MAX, v0 = INT32_MAX, u1 = INT32_MIN, v1 = INT32_MIN;
  for (const auto& q : query) {
    u0 = std::min(u0, q.x());
    v0 = std::min(v0, q.y());
    u1 = std::max(u1, q.x());
    v1 = std::max(v1, q.y());
  }
  const int half = static_cast<int>(std::ceil(search / model.resolution()));
  cv::Mat templ = cv::Mat::zeros(v1 - v0 + 1, u1 - u0 + 1, CV_32F);
  for (const auto& q : query) templ.at<float>(q.y() - v0, q.x() - u0) = 1.0f;
  cv::Mat image = cv::Mat::zeros(templ.rows + 2 * half, templ.cols + 2 * half, CV_32F);
  for (int v = 0; v < image.rows; ++v)
    for (int u = 0; u < image.cols; ++u) {
      const int mu = u0 - half + u, mv = v0 - half + v;
      if (model.Contains(mu, mv) && model.IsWall(mu, mv)) image.at<float>(v, u) = 1.0f;
    }
  cv::Mat result;
  cv::matchTemplate(image, templ, result, cv::TM_CCORR_NORMED);
  cv::Point best;
  cv::minMaxLoc(result, nullptr, nullptr, nullptr, &best);
  return Eigen::Vector2d((best.x - half) * model.resolution(),
                         (best.y - half) * model.resolution());
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 200;
  bool realistic = false;
  uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--trials") && i + 1 < argc) {
      trials = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--realistic")) {
      realistic = true;
    } else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: %s [--trials N] [--realistic] [--seed S]\n", argv[0]);
      return 2;
    }
  }
  digital_map::DigitalMapConfig config;
  config.file = std::string(NAVGRAPH_DATA_DIR) + "/osm/monaco-latest.osm.pbf";
  config.bbox = digital_map::LatLonBox{43.7314, 7.41415, 43.7376, 7.42285};
  const digital_map::DigitalMap truth = digital_map::LoadDigitalMap(config);
  const digital_map::MapWithErrors downloaded = digital_map::ApplyMapErrors(
      truth, realistic ? digital_map::RealisticMap() : digital_map::ExactMap());
  // The world without the buildings gone from it; the model from the downloaded map.
  digital_map::DigitalMap world = truth;
  for (auto g = downloaded.gone.rbegin(); g != downloaded.gone.rend(); ++g)
    world.buildings.erase(world.buildings.begin() + static_cast<std::ptrdiff_t>(*g));
  const digital_map::WallIndex world_walls(world);
  const digital_map::WallIndex map_walls(downloaded.map);
  const auto t_model = Clock::now();
  const digital_map::ModelImage model = digital_map::RasterizeWalls(downloaded.map);
  const double model_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_model).count();

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Vector2d> street_points;
  for (const auto& s : truth.streets)
    for (size_t i = 0; i + 1 < s.centerline.size(); ++i)
      for (double t = 0; t < 1.0; t += 0.1)
        street_points.push_back(s.centerline[i] + t * (s.centerline[i + 1] - s.centerline[i]));

  localization::WallMatcherConfig matcher;
  localization::GaussianAzimuthConfig azimuth;
  int ours_right = 0, template_right = 0, ours_refused = 0, azimuth_right = 0, azimuth_given = 0,
      done = 0;
  std::vector<double> ours_ms, template_ms, azimuth_ms, ours_error, template_error, azimuth_error;
  while (done < trials) {
    const Eigen::Vector2d at = street_points[static_cast<size_t>(unit(rng) * street_points.size())];
    if (!(at.x() > truth.min.x() + 35 && at.x() < truth.max.x() - 35 &&
          at.y() > truth.min.y() + 35 && at.y() < truth.max.y() - 35))
      continue;
    bool inside = false;
    for (const auto& w : world_walls.Near(at, 3.0)) inside = inside || w.length > 0;
    if (inside) continue;  // a street point too near a wall (or inside a building)
    const double heading = 2 * std::numbers::pi * unit(rng);
    const std::vector<msgs::Point> cloud = Cloud(world_walls, at, heading, rng);
    if (cloud.size() < 500) continue;  // an open square: nothing to match
    ++done;
    const Eigen::Vector2d error((unit(rng) * 2 - 1) * 3.0, (unit(rng) * 2 - 1) * 3.0);
    const double heading_error = (unit(rng) * 2 - 1) * std::numbers::pi / 180.0;

    const auto t0 = Clock::now();
    const localization::GaussianMap g = localization::DominantNormals(cloud, azimuth);
    std::vector<std::pair<double, double>> facing;
    for (const auto& w : map_walls.Near(at + error, 30.0))
      if ((at + error - 0.5 * (w.segment->a + w.segment->b)).dot(w.segment->normal) > 0)
        facing.emplace_back(w.angle, w.length);
    const auto directions = localization::MapDirections(facing, azimuth);
    const auto az = localization::MatchAzimuth(g, heading + heading_error, directions, {});
    const auto t1 = Clock::now();
    azimuth_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    if (az.valid) {
      ++azimuth_given;
      azimuth_error.push_back(std::abs(az.correction + heading_error) * 180.0 / std::numbers::pi);
      if (std::abs(az.correction + heading_error) < 0.25 * std::numbers::pi / 180.0)
        ++azimuth_right;
    }
    // Both matchers at the true heading: the position question alone.
    const auto t2 = Clock::now();
    const localization::WallMatch m =
        localization::MatchWalls(g.walls, at + error, heading, model, matcher);
    const auto t3 = Clock::now();
    const auto query = localization::QueryPixels(g.walls, at + error, heading, model, 30.0);
    const Eigen::Vector2d templ = MatchTemplate(query, model, matcher.search);
    const auto t4 = Clock::now();
    ours_ms.push_back(std::chrono::duration<double, std::milli>(t3 - t2).count());
    template_ms.push_back(std::chrono::duration<double, std::milli>(t4 - t3).count());
    const double e_ours = (m.correction + error).norm();
    const double e_templ = (templ + error).norm();
    ours_error.push_back(e_ours);
    template_error.push_back(e_templ);
    if (!m.valid)
      ++ours_refused;
    else if (e_ours < 0.5)
      ++ours_right;
    if (e_templ < 0.5) ++template_right;
  }
  std::printf(
      "Monaco, La Condamine: %zu buildings in the map (%zu missing, %zu gone from the "
      "world), model image %d x %d at %.3f m in %.0f ms; %d trials, errors within ±3 m, "
      "±1°, %s map\n",
      downloaded.map.buildings.size(), downloaded.missing.size(), downloaded.gone.size(),
      model.width(), model.height(), model.resolution(), model_ms, trials,
      realistic ? "realistic" : "exact");
  std::printf(
      "| matcher | right (< 0.5 m) | refused | wrong | median time [ms] "
      "|\n|---|---|---|---|---|\n");
  std::printf("| ours (Eq. 1, graded fit) | %d (%.0f %%) | %d | %d | %.2f |\n", ours_right,
              100.0 * ours_right / trials, ours_refused, trials - ours_right - ours_refused,
              Median(ours_ms));
  std::printf("| cv::matchTemplate (TM_CCORR_NORMED) | %d (%.0f %%) | — | %d | %.2f |\n",
              template_right, 100.0 * template_right / trials, trials - template_right,
              Median(template_ms));
  std::printf(
      "azimuth: a correction in %d of %d trials, right within 0.25° in %d, median residual "
      "%.2f°; median %.2f ms (voxels, normals, peaks and the match)\n",
      azimuth_given, trials, azimuth_right, Median(azimuth_error), Median(azimuth_ms));
  std::printf("position error after the match: ours median %.3f m, matchTemplate median %.3f m\n",
              Median(ours_error), Median(template_error));
  return 0;
}
