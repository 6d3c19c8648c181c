// Node adapters of the human recognition (paper Sec. 4.1) and the human remover (Sec.
// 2.3): perception.cluster, perception.svm, perception.tracker, perception.human_remover.
// The algorithms are plain libraries (euclidean_clustering, cluster_split,
// human_features, svm_classifier, people_tracker, human_remover); these only move
// messages.
//
// Messages between them are Detections: perception.cluster emits every cluster of a
// revolution (point_indices into the obstacle cloud it was given, centroid = the mean of
// its points, size = length, width, height of its x-y principal-axes box, yaw = that
// box's heading); perception.svm keeps the candidate clusters with their P(person) in
// score; perception.tracker emits the people it tracks as boxes (centroid = the box's
// centre) with id, velocity and the weighted recognition score.

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <mutex>
#include <vector>

#include "navgraph/base/object_pool.hpp"
#include "navgraph/engine/registry.hpp"
#include "navgraph/msgs/eigen.hpp"
#include "perception/cluster_split.hpp"
#include "perception/euclidean_clustering.hpp"
#include "perception/front_end.hpp"
#include "perception/human_candidates.hpp"
#include "perception/human_features.hpp"
#include "perception/human_remover.hpp"
#include "perception/people_tracker.hpp"
#include "perception/register.hpp"
#include "perception/svm_classifier.hpp"

namespace navgraph::perception {
namespace {

using engine::AtLeast;
using engine::Between;

constexpr uint16_t kPedestrian = static_cast<uint16_t>(msgs::PointLabel::kPedestrian);
constexpr uint16_t kObstacle = static_cast<uint16_t>(msgs::PointLabel::kObstacle);

msgs::Detection ClusterDetection(std::span<const msgs::Point> points,
                                 std::span<const uint32_t> cluster, uint32_t id) {
  const ClusterShape s = DescribeCluster(points, cluster);
  msgs::Detection d;
  d.id = id;
  d.centroid = {s.centroid.x(), s.centroid.y(), s.centroid.z()};
  d.size = {s.length, s.width, s.max.z() - s.min.z()};
  d.yaw = s.yaw;
  d.point_indices.assign(cluster.begin(), cluster.end());
  return d;
}

// ---- perception.cluster -----------------------------------------------------------

struct ClusterNodeConfig {
  ClusteringConfig clustering;
  bool split = true;
  ClusterSplitConfig splitter;
  ClusterNodeConfig() { clustering = FrontEndConfig().clustering; }
};

std::string Validate(const ClusterNodeConfig& c) {
  std::string e = Validate(c.clustering);
  const std::string s = Validate(c.splitter);
  if (!s.empty()) e += (e.empty() ? "" : "\n") + s;
  return e;
}

struct ClusterWorker {
  EuclideanClusterer clusterer;
  ClusterSplitter splitter;
  Clusters raw, split;
  explicit ClusterWorker(const ClusterNodeConfig& c)
      : clusterer(c.clustering), splitter(c.splitter) {}
};

// Pure per message: may run in parallel (each call borrows a worker).
class ClusterNode : public engine::Node {
 public:
  explicit ClusterNode(const ClusterNodeConfig& config) : config_(config) {}

  void Process(engine::ProcessContext& ctx) override {
    const auto cloud = ctx.Input<msgs::PointCloud>(0);
    auto w = pool_.Borrow([&] { return std::make_unique<ClusterWorker>(config_); });
    w->clusterer.Cluster(cloud->points, &w->raw);
    const Clusters* clusters = &w->raw;
    if (config_.split) {
      w->splitter.Split(cloud->points, w->raw, &w->split);
      clusters = &w->split;
    }
    auto out = std::make_shared<msgs::Detections>();
    out->header = cloud->header;
    out->detections.reserve(clusters->size());
    for (size_t k = 0; k < clusters->size(); ++k) {
      out->detections.push_back(ClusterDetection(cloud->points, (*clusters)[k], uint32_t(k)));
    }
    ctx.Emit(0, std::move(out));
  }

 private:
  ClusterNodeConfig config_;
  base::ObjectPool<ClusterWorker> pool_;
};

// ---- perception.svm ---------------------------------------------------------------

struct SvmNodeConfig {
  std::string model;
  double threshold = 0.5;  // P(person) at or above which a cluster is labelled a person
  CandidateConfig candidates;
  HumanFeatureConfig features;
};

// Detections (from perception.cluster) index into the cloud they were made from: the
// primary input. Pure per message.
class SvmNode : public engine::Node {
 public:
  explicit SvmNode(const SvmNodeConfig& config) : config_(config) {}

  void Open() override {
    classifier_ =
        HumanClassifier::Load(config_.model, ModelLayout(config_.features), kHumanFeatureDims);
  }

  void Process(engine::ProcessContext& ctx) override {
    const auto cloud = ctx.Input<msgs::PointCloud>(0);
    const auto clusters = ctx.Input<msgs::Detections>(1);
    auto out = std::make_shared<msgs::Detections>();
    out->header = cloud->header;
    if (!clusters) {  // nothing joined within the tolerance
      ctx.Emit(0, std::move(out));
      return;
    }
    std::vector<float> features;
    {
      auto extractor =
          pool_.Borrow([&] { return std::make_unique<HumanFeatureExtractor>(config_.features); });
      for (const msgs::Detection& d : clusters->detections) {
        for (uint32_t i : d.point_indices) {
          if (i >= cloud->points.size()) {
            throw std::invalid_argument("cluster " + std::to_string(d.id) + " has point index " +
                                        std::to_string(i) + " past the cloud's " +
                                        std::to_string(cloud->points.size()) +
                                        " points: the clusters are not of this cloud");
          }
        }
        const ClusterShape shape = DescribeCluster(cloud->points, d.point_indices);
        if (!IsCandidate(shape, config_.candidates)) continue;
        out->detections.push_back(d);
        features.resize(features.size() + kHumanFeatureDims);
        extractor->Compute(cloud->points, d.point_indices,
                           std::span<float>(features).last(kHumanFeatureDims));
      }
    }  // the extractor goes back to the pool
    const int n = static_cast<int>(out->detections.size());
    std::vector<double> probabilities(n);
    if (n > 0) classifier_.Score(features, n, {}, probabilities);
    for (int k = 0; k < n; ++k) {
      msgs::Detection& d = out->detections[k];
      d.score = static_cast<float>(probabilities[k]);
      d.label = probabilities[k] >= config_.threshold ? kPedestrian : kObstacle;
    }
    ctx.Emit(0, std::move(out));
  }

 private:
  SvmNodeConfig config_;
  HumanClassifier classifier_;
  base::ObjectPool<HumanFeatureExtractor> pool_;
};

// ---- perception.tracker -----------------------------------------------------------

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
    const auto candidates = ctx.Input<msgs::Detections>(0);
    const auto cloud = ctx.Input<msgs::PointCloud>(1);
    const auto pose = ctx.Input<msgs::PoseStamped>(2);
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
      d.label = t->is_person ? kPedestrian : static_cast<uint16_t>(msgs::PointLabel::kUnknown);
      if (t->observation >= 0) {
        const auto& src = candidates->detections[size_t(t->observation)].point_indices;
        d.point_indices = src;
      }
      out->detections.push_back(std::move(d));
    }
    ctx.Emit(0, std::move(out));
  }

 private:
  TrackerNodeConfig config_;
  PeopleTracker tracker_;
  Eigen::Isometry3d mount_ = Eigen::Isometry3d::Identity();
  std::vector<Observation> observations_;
  Clusters clusters_;
};

// ---- perception.human_remover -----------------------------------------------------

class HumanRemoverNode : public engine::Node {
 public:
  explicit HumanRemoverNode(const HumanRemoverConfig& config) : config_(config) {}

  void Process(engine::ProcessContext& ctx) override {
    const auto cloud = ctx.Input<msgs::PointCloud>(0);
    const auto people = ctx.Input<msgs::Detections>(1);
    std::vector<PersonRegion> regions;
    if (people) {
      for (const msgs::Detection& d : people->detections) {
        PersonRegion r;
        r.center = Eigen::Vector2f(d.centroid[0], d.centroid[1]);
        r.half_extent = Eigen::Vector2f(std::max(0.f, d.size[0] / 2), std::max(0.f, d.size[1] / 2));
        r.yaw = d.yaw;
        r.z_min = d.centroid[2] - std::max(0.f, d.size[2] / 2);
        r.z_max = d.centroid[2] + std::max(0.f, d.size[2] / 2);
        r.track_id = d.id;
        regions.push_back(r);
      }
    }
    RemovalResult result;
    RemoveHumans(cloud->points, regions, config_, &result);
    auto pick = [&](const std::vector<uint32_t>& indices) {
      auto out = std::make_shared<msgs::PointCloud>();
      out->header = cloud->header;
      out->points.reserve(indices.size());
      for (uint32_t i : indices) out->points.push_back(cloud->points[i]);
      return out;
    };
    ctx.Emit(0, pick(result.kept));
    ctx.Emit(1, pick(result.removed));
  }

 private:
  HumanRemoverConfig config_;
};

}  // namespace

void RegisterRecognitionNodes(engine::Registry& registry) {
  {
    static const engine::ConfigBinder<ClusterNodeConfig> binder = [] {
      engine::ConfigBinder<ClusterNodeConfig> b;
      using C = ClusterNodeConfig;
      b.Param("tolerance", &C::clustering, &ClusteringConfig::tolerance, "m",
              "Points within this 3D distance are in one cluster (single linkage, as PCL's "
              "EuclideanClusterExtraction)",
              Between(0.01, 10.0))
          .Param("min_points", &C::clustering, &ClusteringConfig::min_points, "",
                 "Smaller clusters are dropped", AtLeast(1))
          .Param("max_points", &C::clustering, &ClusteringConfig::max_points, "",
                 "Larger clusters are dropped", AtLeast(1))
          .Param("split", &C::split, "",
                 "Split clusters of a person and a wall, pole or another person (PCA + boxes)");
      return b;
    }();
    engine::NodeType t;
    t.kind = "perception.cluster";
    t.summary = "Euclidean clustering + PCA split of merged clusters (paper Sec. 4.1)";
    t.description =
        "Clusters the points by Euclidean distance (exactly the clusters of PCL's "
        "EuclideanClusterExtraction, on a voxel grid), then splits clusters that hold a person "
        "next to a wall, tree or pole, or people walking together, along their principal axis "
        "(docs/perception.md). Emits one detection per cluster: point_indices into the input "
        "cloud, centroid, the x-y principal-axes box (size = length, width, height; yaw).";
    t.inputs = {engine::Port<msgs::PointCloud>("cloud", "Obstacle points (ground removed)")};
    t.outputs = {engine::Port<msgs::Detections>("clusters", "Every cluster of the cloud")};
    t.params = binder.specs();
    t.parallel_safe = true;
    t.check = [](const engine::ParamValues& v) { return Validate(binder.Build(v)); };
    t.make_node = [](const engine::ParamValues& v) {
      return std::make_unique<ClusterNode>(binder.Build(v));
    };
    registry.Add(std::move(t));
  }
  {
    static const engine::ConfigBinder<SvmNodeConfig> binder = [] {
      engine::ConfigBinder<SvmNodeConfig> b;
      using C = SvmNodeConfig;
      using G = CandidateConfig;
      b.Required("model", &C::model,
                 "Classifier file written by `navgraph train-svm` (graphs/models/human_svm.yml.gz)")
          .Param("threshold", &C::threshold, "",
                 "P(person) at or above which a cluster is labelled a person", Between(0.0, 1.0))
          .Param("min_points", &C::candidates, &G::min_points, "",
                 "Candidates: at least this many points", AtLeast(1))
          .Param("min_height", &C::candidates, &G::min_height, "m", "Candidates: z extent at least",
                 Between(0.0, 10.0))
          .Param("max_height", &C::candidates, &G::max_height, "m", "Candidates: z extent at most",
                 Between(0.0, 10.0))
          .Param("max_length", &C::candidates, &G::max_length, "m",
                 "Candidates: footprint length at most", Between(0.0, 10.0))
          .Param("max_width", &C::candidates, &G::max_width, "m",
                 "Candidates: footprint width at most", Between(0.0, 10.0))
          .Param("max_range", &C::candidates, &G::max_range, "m",
                 "Candidates: x-y distance from the sensor at most", Between(0.0, 1000.0))
          .Param("ground_z", &C::candidates, &G::ground_z, "m",
                 "Height of the ground in the sensor frame (minus the sensor's height)",
                 Between(-100.0, 100.0))
          .Param("max_bottom_above_ground", &C::candidates, &G::max_bottom_above_ground, "m",
                 "Candidates: lowest point at most this above the ground", Between(0.0, 10.0));
      return b;
    }();
    engine::NodeType t;
    t.kind = "perception.svm";
    t.summary = "Human recognition: 342 shape features + SVM per candidate cluster (Sec. 4.1)";
    t.description =
        "For each cluster whose shape could be a standing or walking person (the candidate "
        "gates), computes the nine features of the paper's Table 1 (342 values, "
        "docs/perception-features.md) and the RBF SVM's P(person) (Platt-calibrated). Emits the "
        "candidates with score = P(person) and label pedestrian (7) at or above threshold, else "
        "obstacle (2). The model must match the feature layout: a model of another layout or "
        "dimension is refused at start, naming the file.";
    t.inputs = {engine::Port<msgs::PointCloud>("cloud", "The cloud the clusters index into"),
                engine::Port<msgs::Detections>("clusters", "perception.cluster's clusters")};
    t.outputs = {engine::Port<msgs::Detections>("detections", "Candidates with P(person)")};
    t.params = binder.specs();
    t.parallel_safe = true;
    t.join = engine::JoinPolicy::kNearestStamp;
    t.check = [](const engine::ParamValues& v) {
      const SvmNodeConfig c = binder.Build(v);
      std::string e = Validate(c.candidates);
      const std::string f = Validate(c.features);
      if (!f.empty()) e += (e.empty() ? "" : "\n") + f;
      return e;
    };
    t.make_node = [](const engine::ParamValues& v) {
      return std::make_unique<SvmNode>(binder.Build(v));
    };
    registry.Add(std::move(t));
  }
  {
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
          .Param("mount_x", &C::mount_x, "m", "Sensor ahead of the pose's base",
                 Between(-10.0, 10.0))
          .Param("mount_y", &C::mount_y, "m", "Sensor left of the base", Between(-10.0, 10.0))
          .Param("mount_z", &C::mount_z, "m", "Sensor above the base", Between(-10.0, 10.0))
          .Param("mount_yaw", &C::mount_yaw, "rad", "Sensor yaw in the base frame",
                 Between(-M_PI, M_PI));
      return b;
    }();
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
    t.params = binder.specs();
    t.parallel_safe = false;
    t.join = engine::JoinPolicy::kNearestStamp;
    t.check = [](const engine::ParamValues& v) { return Validate(binder.Build(v)); };
    t.make_node = [](const engine::ParamValues& v) {
      return std::make_unique<TrackerNode>(binder.Build(v));
    };
    registry.Add(std::move(t));
  }
  {
    static const engine::ConfigBinder<HumanRemoverConfig> binder = [] {
      engine::ConfigBinder<HumanRemoverConfig> b;
      using R = HumanRemoverConfig;
      b.Param("margin", &R::margin, "m", "Grown around each person's box in x-y", Between(0.0, 5.0))
          .Param("margin_below", &R::margin_below, "m",
                 "Removed down to this far below the box (feet in ground cells)", Between(0.0, 5.0))
          .Param("margin_above", &R::margin_above, "m", "Removed up to this far above the box",
                 Between(0.0, 5.0));
      return b;
    }();
    engine::NodeType t;
    t.kind = "perception.human_remover";
    t.summary = "The static cloud: the points of tracked people removed (paper Sec. 2.3)";
    t.description =
        "Removes from the cloud every point inside a person's box (perception.tracker's people, "
        "grown by the margins), so that maps are built without people in them. Emits the rest "
        "(static) and the removed points (people). Points with a non-finite coordinate are kept.";
    t.inputs = {engine::Port<msgs::PointCloud>("cloud", "A revolution (ground and obstacles)"),
                engine::Port<msgs::Detections>("people", "perception.tracker's people",
                                               /*required=*/false)};
    t.outputs = {engine::Port<msgs::PointCloud>("static", "The cloud without people"),
                 engine::Port<msgs::PointCloud>("people", "The removed points")};
    t.params = binder.specs();
    t.parallel_safe = true;
    t.join = engine::JoinPolicy::kNearestStamp;
    t.check = [](const engine::ParamValues& v) { return Validate(binder.Build(v)); };
    t.make_node = [](const engine::ParamValues& v) {
      return std::make_unique<HumanRemoverNode>(binder.Build(v));
    };
    registry.Add(std::move(t));
  }
}

}  // namespace navgraph::perception
