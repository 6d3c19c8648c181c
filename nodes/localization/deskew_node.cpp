// localization.deskew: the node adapter of the revolution deskew; the algorithm is in
// deskew.cpp.

#include <cmath>
#include <memory>

#include "localization/deskew.hpp"
#include "localization/register.hpp"
#include "navgraph/engine/registry.hpp"

namespace navgraph::localization {
namespace {

using engine::Between;

const engine::ConfigBinder<DeskewConfig>& Binder() {
  static const engine::ConfigBinder<DeskewConfig> binder = [] {
    engine::ConfigBinder<DeskewConfig> b;
    b.Choice("reference", &DeskewConfig::reference,
             {{"start", DeskewConfig::Reference::kStart}, {"end", DeskewConfig::Reference::kEnd}},
             "Express the points at the revolution's first firing (stamp unchanged) or its last "
             "(stamp moved there)")
        .Param("track_width", &DeskewConfig::track_width, "m",
               "Distance between the wheels: yaw rate from wheel speeds without a gyro",
               Between(0.01, 10.0))
        .Param("mount_x", &DeskewConfig::mount_x, "m", "Sensor position ahead of the base origin",
               Between(-10.0, 10.0))
        .Param("mount_y", &DeskewConfig::mount_y, "m", "Sensor position left of the base origin",
               Between(-10.0, 10.0))
        .Param("mount_yaw", &DeskewConfig::mount_yaw, "rad", "Sensor yaw in the base frame",
               Between(-M_PI, M_PI));
    return b;
  }();
  return binder;
}

// Port indices: the order of the inputs and outputs RegisterDeskewNode declares.
constexpr int kInCloud = 0, kInOdom = 1, kInImu = 2;
constexpr int kOutCloud = 0;

// Joined by nearest stamp: each revolution with the odometry and gyro samples nearest
// its stamp. The gyro's yaw rate wins over the wheels'; with neither, the cloud passes
// unchanged.
class DeskewNode : public engine::Node {
 public:
  explicit DeskewNode(const DeskewConfig& config) : config_(config) {}

  void Process(engine::ProcessContext& ctx) override {
    const auto cloud = ctx.Input<msgs::PointCloud>(kInCloud);
    const auto odom = ctx.Input<msgs::WheelOdometry>(kInOdom);
    const auto imu = ctx.Input<msgs::Imu>(kInImu);
    if (!odom && !imu) {
      ctx.Emit(kOutCloud, cloud);  // nothing to correct with: shared, not copied
      return;
    }
    PlanarMotion motion;
    if (odom) motion = MotionFromWheels(odom->left_speed, odom->right_speed, config_.track_width);
    if (imu) motion.yaw_rate = imu->angular_velocity[2];
    auto out = std::make_shared<msgs::PointCloud>(*cloud);
    const DeskewResult r = Deskew(config_, motion, out->points);
    out->header.stamp_ns += std::llround(r.reference_time * 1e9);
    ctx.Emit(kOutCloud, std::move(out));
  }

 private:
  DeskewConfig config_;
};

}  // namespace

void RegisterDeskewNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "localization.deskew";
  t.summary = "Motion compensation of a LIDAR revolution with wheel odometry and gyro";
  t.description =
      "Moves every point of a revolution into the sensor frame at one time (its first or "
      "last firing), from the robot's speed (wheel encoders) and yaw rate (gyro, else the "
      "wheels) taken as constant over the revolution (paper Sec. 3.1 dead reckoning). Joins "
      "each cloud with the odometry and gyro samples nearest its stamp; either may be left "
      "unconnected.";
  t.inputs = {engine::Port<msgs::PointCloud>("cloud", "A revolution with per-point times"),
              engine::Port<msgs::WheelOdometry>("odom", "Wheel speeds", /*required=*/false),
              engine::Port<msgs::Imu>("imu", "Gyro: angular_velocity z is the yaw rate",
                                      /*required=*/false)};
  t.outputs = {engine::Port<msgs::PointCloud>("cloud", "The revolution, deskewed")};
  t.params = Binder().specs();
  t.parallel_safe = false;
  t.join = engine::JoinPolicy::kNearestStamp;
  t.check = [](const engine::ParamValues& v) { return Validate(Binder().Build(v)); };
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<DeskewNode>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::localization
