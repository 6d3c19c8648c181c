#pragma once

// A synthetic world for the mapping tests: a 50 m walled yard with six pillars (and four
// sheds), scanned without occlusion (mapper_test, merge_test).

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "navgraph/msgs/messages.hpp"

namespace navgraph::mapping::yard {

using msgs::Point;

struct Box {
  Eigen::Vector3d min, max;
};

// Points on the visible-ish surfaces of the yard within `range` of the sensor, in the
// sensor frame: ground, the four walls and the pillars' faces, every `step` metres, with
// 1 cm of range-like noise. No occlusion: ICP does not need it, and the map's free-space
// update only ever erases less without it.
inline std::vector<Point> Scan(const Eigen::Isometry3d& sensor, double range, std::mt19937& rng,
                               bool with_sheds = false) {
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<Eigen::Vector3d> world;
  const double step = 0.25;
  const Eigen::Vector3d c = sensor.translation();
  auto near = [&](const Eigen::Vector3d& p) {
    return (p - c).norm() <= range && (p - c).norm() > 1.0;
  };
  for (double x = -5; x <= 45; x += step * 2)
    for (double y = -5; y <= 45; y += step * 2)
      if (Eigen::Vector3d p(x, y, 0); near(p)) world.push_back(p);
  for (double t = -5; t <= 45; t += step)
    for (double z = 0; z <= 4; z += step) {
      for (const Eigen::Vector3d& p : {Eigen::Vector3d(t, -5, z), Eigen::Vector3d(t, 45, z),
                                       Eigen::Vector3d(-5, t, z), Eigen::Vector3d(45, t, z)})
        if (near(p)) world.push_back(p);
    }
  // Six pillars and, with_sheds, four sheds against the walls that make the yard look
  // different from every side (a square of bare walls is the same yard turned by 90°).
  std::vector<Box> pillars = {{{8, 6, 0}, {9, 7.5, 3}},     {{30, 3, 0}, {31.5, 4, 2}},
                              {{35, 25, 0}, {36, 27, 3.5}}, {{12, 33, 0}, {14, 34, 2.5}},
                              {{20, 18, 0}, {21, 19, 1.5}}, {{3, 22, 0}, {4.5, 23.2, 3}}};
  if (with_sheds) {
    pillars.insert(pillars.end(), {{{39, 30, 0}, {44, 38, 5}},
                                   {{-4, 37, 0}, {4, 44, 4}},
                                   {{22, -4, 0}, {26, -1.5, 2}},
                                   {{-4, 2, 0}, {-1, 12, 3}}});
  }
  for (const Box& b : pillars) {
    for (double z = b.min.z(); z <= b.max.z(); z += step) {
      for (double x = b.min.x(); x <= b.max.x(); x += step)
        for (const double y : {b.min.y(), b.max.y()})
          if (Eigen::Vector3d p(x, y, z); near(p)) world.push_back(p);
      for (double y = b.min.y(); y <= b.max.y(); y += step)
        for (const double x : {b.min.x(), b.max.x()})
          if (Eigen::Vector3d p(x, y, z); near(p)) world.push_back(p);
    }
  }
  const Eigen::Isometry3d to_sensor = sensor.inverse();
  std::vector<Point> out;
  out.reserve(world.size());
  for (const auto& w : world) {
    Eigen::Vector3d q = to_sensor * w;
    q *= 1.0 + noise(rng) / std::max(1.0, q.norm());
    Point p;
    p.x = float(q.x());
    p.y = float(q.y());
    p.z = float(q.z());
    p.intensity = 40;
    out.push_back(p);
  }
  return out;
}

inline Eigen::Isometry3d Pose(double x, double y, double yaw, double z = 1.5) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x, y, z));
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return t;
}

}  // namespace navgraph::mapping::yard
