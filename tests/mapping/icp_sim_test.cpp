// ICP on simulated HDL-32E scans where the truth is known (issue: ≤ 1 cm and ≤ 0.05°).
// A procedural city with its props (trees, poles, parked cars); the simulated sensor
// (drivers/sim, with its 2 cm range noise, drop-outs and the real packet encoding) casts
// one revolution at each of two poses 0.5–1 m apart; each scan is decoded by the real
// HDL-32E decoder into the sensor frame. ICP starts from an odometry-like guess: the true
// relative pose perturbed by a few centimetres and about a degree.
//
// The sensor stands still during each revolution (the pose function is constant), so the
// scans carry no motion distortion: deskewing is another node's job.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "mapping/icp.hpp"
#include "sim/core/lidar.hpp"
#include "sim/core/raycast.hpp"
#include "sim/mesh/mesh_builder.hpp"
#include "sim/world/procedural_city.hpp"
#include "sim/world/props.hpp"
#include "velodyne/hdl32e.hpp"

namespace navgraph::mapping {
namespace {

constexpr double kDeg = M_PI / 180.0;

class SimPair : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sim::CityConfig city;
    city.blocks_x = 3;
    city.blocks_y = 3;
    world_ = new sim::WorldDescription(sim::GenerateCity(city));
    sim::PlaceProps(*world_, sim::PropConfig{});
    caster_ = new sim::RayCaster(sim::BuildWorldMesh(*world_));
  }
  static void TearDownTestSuite() {
    delete caster_;
    delete world_;
    caster_ = nullptr;
    world_ = nullptr;
  }

  // One revolution from a fixed sensor pose (sensor frame: x forward, y left, z up),
  // decoded into the sensor frame.
  static std::vector<msgs::Point> Scan(const Eigen::Isometry3d& sensor, uint64_t seed) {
    sim::LidarConfig config;  // default noise: 2 cm range σ, drop-outs, intensity noise
    config.seed = seed;
    sim::Hdl32eSim lidar(config, 0);
    velodyne::PacketDecoder decoder({.min_range = 0.5, .max_range = 130.0});
    std::vector<msgs::Point> points;
    // 181 packets = one revolution at 10 Hz.
    for (int p = 0; p < 181; ++p) {
      sim::LidarPacket packet;
      lidar.Next(
          *caster_, [&](double) { return sensor; }, &packet);
      velodyne::DecodedPacket info;
      decoder.Decode(packet.data, &points, &info);
    }
    return points;
  }

  // A sensor pose 1.8 m above the middle of a road, looking along it.
  static Eigen::Isometry3d OnRoad(size_t road, double along, double yaw_offset) {
    const auto& c = world_->roads.at(road).centerline;
    const Eigen::Vector2d a = c[0], b = c[1];
    const Eigen::Vector2d d = (b - a).normalized();
    const Eigen::Vector2d p = a + d * (0.5 * (b - a).norm() + along);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::AngleAxisd(std::atan2(d.y(), d.x()) + yaw_offset, Eigen::Vector3d::UnitZ())
                     .toRotationMatrix();
    t.translation() = Eigen::Vector3d(p.x(), p.y(), 1.8);
    return t;
  }

  static sim::WorldDescription* world_;
  static sim::RayCaster* caster_;
};

sim::WorldDescription* SimPair::world_ = nullptr;
sim::RayCaster* SimPair::caster_ = nullptr;

double TranslationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.inverse() * b).translation().norm();
}
double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd((a.inverse() * b).linear()).angle() / kDeg;
}

TEST_F(SimPair, RecoversTheRelativePoseFromAPerturbedOdometryGuess) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int pairs = 0;
  for (size_t road = 0; road < world_->roads.size() && pairs < 3; road += 2) {
    if (world_->roads[road].centerline.size() < 2) continue;
    // Scans 0.5–1 m apart along the road, the second turned by up to 3°.
    const double step = 0.75 + 0.25 * u(rng);
    const Eigen::Isometry3d pose_target = OnRoad(road, 0.0, 0.0);
    const Eigen::Isometry3d pose_source = OnRoad(road, step, 3 * kDeg * u(rng));
    const Eigen::Isometry3d truth = pose_target.inverse() * pose_source;  // T_target_source
    const auto target = Scan(pose_target, 100 + road);
    const auto source = Scan(pose_source, 200 + road);
    ASSERT_GT(target.size(), 30000u);
    ASSERT_GT(source.size(), 30000u);

    // Odometry-like guess: a few cm and about a degree off.
    Eigen::Isometry3d error = Eigen::Isometry3d::Identity();
    error.translation() = Eigen::Vector3d(0.05 * u(rng), 0.05 * u(rng), 0.02 * u(rng));
    const Eigen::Vector3d axis = Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 1.0).normalized();
    error.linear() = Eigen::AngleAxisd(1.0 * kDeg, axis).toRotationMatrix();
    const Eigen::Isometry3d guess = truth * error;

    const IcpResult r = Align(target, source, guess);
    ASSERT_TRUE(r.converged) << "road " << road << ": " << r.message;
    const double et = TranslationError(r.t_target_source, truth);
    const double er = RotationErrorDeg(r.t_target_source, truth);
    std::printf("road %zu: step %.2f m, guess off %.1f mm / %.2f°, ICP %.1f mm / %.3f° (%s)\n",
                road, truth.translation().norm(), 1e3 * TranslationError(guess, truth),
                RotationErrorDeg(guess, truth), 1e3 * et, er, r.message.c_str());
    EXPECT_LT(et, 0.01) << "road " << road;
    EXPECT_LT(er, 0.05) << "road " << road;
    ++pairs;
  }
  EXPECT_EQ(pairs, 3);
}

}  // namespace
}  // namespace navgraph::mapping
