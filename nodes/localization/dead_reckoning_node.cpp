// localization.dead_reckoning: the node adapter of the differential-drive dead reckoning
// (paper Sec. 3, dead_reckoning.cpp's DeadReckoner): wheel speeds, with the gyro's yaw
// rate when connected, integrated into the robot's pose in the odometry frame. What the
// tracker needs to follow people from a moving robot, and the first guess of every
// localisation.

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "localization/dead_reckoning.hpp"
#include "localization/register.hpp"
#include "navgraph/engine/registry.hpp"

namespace navgraph::localization {
namespace {

using engine::Between;

struct DeadReckoningConfig {
  double track_width = 0.5;
  std::string frame_id = "odom";
};

const engine::ConfigBinder<DeadReckoningConfig>& Binder() {
  static const engine::ConfigBinder<DeadReckoningConfig> binder = [] {
    engine::ConfigBinder<DeadReckoningConfig> b;
    b.Param("track_width", &DeadReckoningConfig::track_width, "m",
            "Distance between the wheels: yaw rate from wheel speeds without a gyro",
            Between(0.01, 10.0))
        .Param("frame_id", &DeadReckoningConfig::frame_id, "",
               "Frame of the output poses (the odometry frame: the start pose is its origin)");
    return b;
  }();
  return binder;
}

// Port indices: the order of the inputs and outputs RegisterDeadReckoningNode declares.
constexpr int kInOdom = 0, kInImu = 1;
constexpr int kOutPose = 0;

// Serial: the pose is the integral of every sample so far.
class DeadReckoningNode : public engine::Node {
 public:
  explicit DeadReckoningNode(const DeadReckoningConfig& config)
      : config_(config), reckoner_(config.track_width) {}

  void Process(engine::ProcessContext& ctx) override {
    const auto odom = ctx.Input<msgs::WheelOdometry>(kInOdom);
    const auto imu = ctx.Input<msgs::Imu>(kInImu);
    std::optional<double> yaw_rate;
    if (imu && std::isfinite(imu->angular_velocity[2])) yaw_rate = imu->angular_velocity[2];
    if (!reckoner_.Add(odom->header.stamp_ns, odom->left_speed, odom->right_speed, yaw_rate) &&
        emitted_) {
      return;  // a stamp not after the previous one: nothing new
    }
    emitted_ = true;
    const Pose2& p = reckoner_.pose();
    auto out = std::make_shared<msgs::PoseStamped>();
    out->header = odom->header;
    out->header.frame_id = config_.frame_id;
    out->pose.position = {p.x, p.y, 0.0};
    out->pose.orientation = {std::cos(p.theta / 2), 0.0, 0.0, std::sin(p.theta / 2)};
    ctx.Emit(kOutPose, std::move(out));
  }

 private:
  DeadReckoningConfig config_;
  DeadReckoner reckoner_;
  bool emitted_ = false;
};

}  // namespace

void RegisterDeadReckoningNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "localization.dead_reckoning";
  t.summary = "Robot pose from wheel odometry and gyro (paper Sec. 3 dead reckoning)";
  t.description =
      "Integrates each wheel-speed sample along an exact arc (constant speed and yaw rate over "
      "the sample's interval), with the yaw rate of the gyro sample nearest in time when the "
      "imu port is connected (wheel slip does not bend it), else the wheels'. Emits the base's "
      "pose in the odometry frame (origin = the first sample's pose) for every sample.";
  t.inputs = {engine::Port<msgs::WheelOdometry>("odom", "Wheel speeds"),
              engine::Port<msgs::Imu>("imu", "Gyro: angular_velocity z is the yaw rate",
                                      /*required=*/false)};
  t.outputs = {engine::Port<msgs::PoseStamped>("pose", "The base's pose in the odometry frame")};
  t.params = Binder().specs();
  t.parallel_safe = false;
  t.join = engine::JoinPolicy::kNearestStamp;
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<DeadReckoningNode>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::localization
