#pragma once

// Synthetic pose graphs with known ground truth for the pose-graph tests: a robot that
// drives two laps of a loop, odometry edges i → i+1 and loop closures between the laps.

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "mapping/pose_graph.hpp"
#include "mapping/pose_graph_math.hpp"

namespace navgraph::mapping::testing {

struct Synthetic2D {
  std::vector<Se2::State> truth;
  PoseGraph2D graph;  // initial estimates: the noisy odometry chained
};
struct Synthetic3D {
  std::vector<Se3::State> truth;
  PoseGraph3D graph;
};

// `per_lap` poses on a circle of radius 10 m, `laps` laps; loop closures from every
// pose of lap ≥ 2 to the pose one lap before. Noise σ on translation [m] and angle
// [rad] (0 = exact measurements); the information is the noise's.
inline Synthetic2D MakeLoop2D(int per_lap, int laps, double sigma_t, double sigma_r,
                              uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Synthetic2D s;
  const int count = per_lap * laps;
  for (int i = 0; i < count; ++i) {
    const double a = 2.0 * std::numbers::pi * i / per_lap;
    const double r = 10.0 + 0.3 * i / per_lap;  // a slow spiral: laps do not coincide
    s.truth.push_back(MakeSe2(r * std::cos(a), r * std::sin(a), a + std::numbers::pi / 2));
  }
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  const double st = sigma_t > 0 ? sigma_t : 0.01, sr = sigma_r > 0 ? sigma_r : 0.01;
  info.diagonal() << 1.0 / (st * st), 1.0 / (st * st), 1.0 / (sr * sr);
  auto noisy = [&](const Se2::State& rel) {
    return Compose(rel, MakeSe2(sigma_t * n(rng), sigma_t * n(rng), sigma_r * n(rng)));
  };
  std::vector<Se2::State> odometry;
  for (int i = 0; i + 1 < count; ++i) {
    odometry.push_back(noisy(Compose(Inverse(s.truth[i]), s.truth[i + 1])));
  }
  Se2::State x = s.truth[0];
  for (int i = 0; i < count; ++i) {
    s.graph.AddVertex(i, Se2::ToPose(x));
    if (i + 1 < count) x = Compose(x, odometry[i]);
  }
  for (int i = 0; i + 1 < count; ++i) s.graph.AddEdge(i, i + 1, Se2::ToPose(odometry[i]), info);
  for (int i = per_lap; i < count; ++i) {
    const Se2::State z = noisy(Compose(Inverse(s.truth[i - per_lap]), s.truth[i]));
    s.graph.AddEdge(i - per_lap, i, Se2::ToPose(z), info);
  }
  return s;
}

// A helix of `laps` turns with `per_lap` poses, rolling and pitching as it goes.
inline Synthetic3D MakeLoop3D(int per_lap, int laps, double sigma_t, double sigma_r,
                              uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Synthetic3D s;
  const int count = per_lap * laps;
  for (int i = 0; i < count; ++i) {
    const double a = 2.0 * std::numbers::pi * i / per_lap;
    Se3::State p;
    p.t = Eigen::Vector3d(10.0 * std::cos(a), 10.0 * std::sin(a), 0.5 * i / per_lap);
    p.q = Eigen::AngleAxisd(a + std::numbers::pi / 2, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(0.2 * std::sin(3 * a), Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(0.1 * std::cos(2 * a), Eigen::Vector3d::UnitY());
    s.truth.push_back(p);
  }
  const double st = sigma_t > 0 ? sigma_t : 0.01, sr = sigma_r > 0 ? sigma_r : 0.01;
  Eigen::Matrix<double, 6, 6> info = Eigen::Matrix<double, 6, 6>::Zero();
  // The error's rotation part is the quaternion's vector part, ≈ half the angle.
  info.diagonal() << Eigen::Vector3d::Constant(1.0 / (st * st)),
      Eigen::Vector3d::Constant(4.0 / (sr * sr));
  auto noisy = [&](const Se3::State& rel) {
    const double d[6] = {sigma_t * n(rng),       sigma_t * n(rng),       sigma_t * n(rng),
                         0.5 * sigma_r * n(rng), 0.5 * sigma_r * n(rng), 0.5 * sigma_r * n(rng)};
    return Oplus(rel, d);
  };
  std::vector<Se3::State> odometry;
  for (int i = 0; i + 1 < count; ++i) {
    odometry.push_back(noisy(Compose(Inverse(s.truth[i]), s.truth[i + 1])));
  }
  Se3::State x = s.truth[0];
  for (int i = 0; i < count; ++i) {
    s.graph.AddVertex(i, Se3::ToPose(x));
    if (i + 1 < count) x = Compose(x, odometry[i]);
  }
  for (int i = 0; i + 1 < count; ++i) s.graph.AddEdge(i, i + 1, Se3::ToPose(odometry[i]), info);
  for (int i = per_lap; i < count; ++i) {
    const Se3::State z = noisy(Compose(Inverse(s.truth[i - per_lap]), s.truth[i]));
    s.graph.AddEdge(i - per_lap, i, Se3::ToPose(z), info);
  }
  return s;
}

}  // namespace navgraph::mapping::testing
