// perception.tracker: the node adapter of the people tracker (paper Sec. 4.1,
// people_tracker.cpp) and of the regions the human remover takes out (human_remover.cpp).
//
// It emits the people it tracks as Detections: boxes (centroid = the box's centre, size,
// yaw) with the track's id, velocity and weighted recognition score; perception.human_remover
// and perception.snapshot read them.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "navgraph/engine/registry.hpp"
#include "navgraph/msgs/eigen.hpp"
#include "perception/clusters.hpp"
#include "perception/human_remover.hpp"
#include "perception/people_tracker.hpp"
#include "perception/perception_nodes.hpp"
#include "perception/register.hpp"

namespace navgraph::perception {
namespace {

using engine::Between;

struct TrackerNodeConfig {
  TrackerConfig tracker;
  HumanRemoverConfig regions;  // min_score, remove_coasting, coast growth
  // The sensor in the base frame of the poses (as localization.deskew's mount).
  double mount_x = 0.0, mount_y = 0.0, mount_z = 0.0, mount_yaw = 0.0;
};

std::string Validate(const TrackerNodeConfig& c) {
  std::string e = Validate(c.tracker);
  const std::string r = Validate(c.regions);
  if (!r.empty()) e += (e.empty() ? "" : "\n") + r;
  return e;
}

const engine::ConfigBinder<TrackerNodeConfig>& Binder() {
  static const engine::ConfigBinder<TrackerNodeConfig> binder = [] {
    engine::ConfigBinder<TrackerNodeConfig> b;
    using C = TrackerNodeConfig;
    using T = TrackerConfig;
    using R = HumanRemoverConfig;
    b.Param("gate_mahalanobis", &C::tracker, &T::gate_mahalanobis, "",
            "Association gate: Mahalanobis distance", Between(0.1, 100.0))
        .Param("gate_distance", &C::tracker, &T::gate_distance, "m",
               "Association gate: Euclidean distance at most", Between(0.01, 100.0))
        .Param("gate_min_distance", &C::tracker, &T::gate_min_distance, "m",
               "Observations this close always pass the gate", Between(0.0, 100.0))
        .Param("acceleration_sigma", &C::tracker, &T::acceleration_sigma, "m/s^2",
               "Process noise of the constant-velocity model", Between(0.001, 100.0))
        .Param("measurement_sigma", &C::tracker, &T::measurement_sigma, "m",
               "Noise of a cluster's centroid", Between(0.001, 10.0))
        .Param("max_speed", &C::tracker, &T::max_speed, "m/s", "Speed of a person at most",
               Between(0.1, 100.0))
        .Param("score_weight", &C::tracker, &T::score_weight, "",
               "Weight of the newest recognition in the track's score (Sec. 4.1)",
               Between(0.0, 1.0))
        .Param("person_enter_score", &C::tracker, &T::person_enter_score, "",
               "A track becomes a person at this score", Between(0.0, 1.0))
        .Param("person_exit_score", &C::tracker, &T::person_exit_score, "",
               "A person stops being one below this score", Between(0.0, 1.0))
        .Param("confirm_frames", &C::tracker, &T::confirm_frames, "",
               "Candidate frames before a track can be a person", Between(1, 1000))
        .Param("max_coast_time", &C::tracker, &T::max_coast_time, "s",
               "A confirmed track unseen this long is dropped", Between(0.0, 100.0))
        .Param("min_score", &C::regions, &R::min_score, "",
               "Tracks with this score (or a person) are emitted and removed from the map",
               Between(0.0, 2.0))
        .Param("remove_coasting", &C::regions, &R::remove_coasting, "",
               "Emit coasting tracks (not seen this revolution) at their predicted position")
        .Param("mount_x", &C::mount_x, "m", "Sensor ahead of the pose's base", Between(-10.0, 10.0))
        .Param("mount_y", &C::mount_y, "m", "Sensor left of the base", Between(-10.0, 10.0))
        .Param("mount_z", &C::mount_z, "m", "Sensor above the base", Between(-10.0, 10.0))
        .Param("mount_yaw", &C::mount_yaw, "rad", "Sensor yaw in the base frame",
               Between(-M_PI, M_PI));
    return b;
  }();
  return binder;
}

// Port indices: the order of the inputs and outputs RegisterTrackerNode declares.
constexpr int kInDetections = 0, kInCloud = 1, kInPose = 2;
constexpr int kOutPeople = 0;

// Serial: the tracks are state. Inputs joined by nearest stamp: the candidates (primary),
// the cloud they index into (for the people's boxes) and, optionally, the robot's pose
// (without it the sensor is taken to stand still).
class TrackerNode : public engine::Node {
 public:
  explicit TrackerNode(const TrackerNodeConfig& config)
      : config_(config), tracker_(config.tracker) {
    mount_ = Eigen::Translation3d(config.mount_x, config.mount_y, config.mount_z) *
             Eigen::AngleAxisd(config.mount_yaw, Eigen::Vector3d::UnitZ());
  }

  void Process(engine::ProcessContext& ctx) override {
    const auto candidates = ctx.Input<msgs::Detections>(kInDetections);
    const auto cloud = ctx.Input<msgs::PointCloud>(kInCloud);
    const auto pose = ctx.Input<msgs::PoseStamped>(kInPose);
    Eigen::Isometry3d sensor_to_world = Eigen::Isometry3d::Identity();
    if (pose) sensor_to_world = msgs::ToIsometry(pose->pose) * mount_;
    observations_.clear();
    clusters_.clear();
    for (size_t k = 0; k < candidates->detections.size(); ++k) {
      const msgs::Detection& d = candidates->detections[k];
      Observation o;
      o.centroid = Eigen::Vector3f(d.centroid[0], d.centroid[1], d.centroid[2]);
      const float c = std::abs(std::cos(d.yaw)), s = std::abs(std::sin(d.yaw));
      o.size =
          Eigen::Vector3f(c * d.size[0] + s * d.size[1], s * d.size[0] + c * d.size[1], d.size[2]);
      o.probability = std::clamp(d.score, 0.f, 1.f);
      o.candidate = true;
      o.cluster = static_cast<uint32_t>(k);
      observations_.push_back(o);
      clusters_.Add(d.point_indices);
    }
    const std::span<const Track> tracks =
        tracker_.Update(candidates->header.stamp_ns, sensor_to_world, observations_);
    const std::vector<PersonRegion> regions =
        RegionsFromTracks(tracks, observations_, cloud->points, clusters_, config_.regions);
    const Eigen::Matrix3d world_to_sensor = sensor_to_world.rotation().transpose();
    auto out = std::make_shared<msgs::Detections>();
    out->header = candidates->header;
    for (const PersonRegion& r : regions) {
      const Track* t = nullptr;
      for (const Track& tr : tracks) {
        if (tr.id == r.track_id) t = &tr;
      }
      if (t == nullptr) continue;
      msgs::Detection d;
      d.id = t->id;
      d.centroid = {r.center.x(), r.center.y(), 0.5f * (r.z_min + r.z_max)};
      d.size = {2 * r.half_extent.x(), 2 * r.half_extent.y(), r.z_max - r.z_min};
      d.yaw = r.yaw;
      const Eigen::Vector3d v =
          world_to_sensor * Eigen::Vector3d(t->velocity.x(), t->velocity.y(), 0.0);
      d.velocity = {float(v.x()), float(v.y()), float(v.z())};
      d.score = t->person_score;
      d.label = t->is_person ? kPedestrianLabel : kUnknownLabel;
      if (t->observation >= 0) {
        const auto& src = candidates->detections[size_t(t->observation)].point_indices;
        d.point_indices = src;
      }
      out->detections.push_back(std::move(d));
    }
    ctx.Emit(kOutPeople, std::move(out));
  }

 private:
  TrackerNodeConfig config_;
  PeopleTracker tracker_;
  Eigen::Isometry3d mount_ = Eigen::Isometry3d::Identity();
  std::vector<Observation> observations_;
  Clusters clusters_;
};

}  // namespace

void RegisterTrackerNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "perception.tracker";
  t.summary = "People tracking: constant-velocity Kalman filters weighted by recognition";
  t.description =
      "Tracks the candidate clusters in the odometry frame (the pose input; without it the "
      "sensor stands still) with a constant-velocity Kalman filter each, a global assignment "
      "on gated Mahalanobis costs, and the paper's weighting of a track by its previous "
      "recognition results (Sec. 4.1): a person only after several frames, kept through a few "
      "low-scoring or missed ones (docs/perception-tracking.md). Emits the people as boxes in "
      "the sensor frame (centroid = box centre, size, yaw), id = track id, velocity over "
      "ground in the sensor's axes, score = the track's weighted P(person), label pedestrian "
      "once confirmed; point_indices = the cluster seen this revolution, if any.";
  t.inputs = {engine::Port<msgs::Detections>("detections", "perception.svm's candidates"),
              engine::Port<msgs::PointCloud>("cloud", "The cloud they index into"),
              engine::Port<msgs::PoseStamped>("pose", "The robot's pose (odometry frame)",
                                              /*required=*/false)};
  t.outputs = {engine::Port<msgs::Detections>("people", "Tracked people")};
  t.params = Binder().specs();
  t.parallel_safe = false;
  t.join = engine::JoinPolicy::kNearestStamp;
  t.check = [](const engine::ParamValues& v) { return Validate(Binder().Build(v)); };
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<TrackerNode>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::perception
