#include "mapping/mapper.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/violation.hpp"

namespace navgraph::mapping {
namespace {

using Info6 = Eigen::Matrix<double, 6, 6>;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// g2o's EDGE_SE3 error is [t; q_vec], q_vec ≈ δθ/2: an information over [δt; δθ] becomes
// D·Ω·D with D = diag(1, 1, 1, 2, 2, 2) (icp.hpp, IcpResult::information).
Info6 ToG2oInformation(const Info6& over_rotation_vector) {
  Eigen::Matrix<double, 6, 1> d;
  d << 1, 1, 1, 2, 2, 2;
  return d.asDiagonal() * over_rotation_vector * d.asDiagonal();
}

// The odometry edge's information over g2o's error from the noise model (Sec. 5.1: the
// edges' information matrices weight the sum of Eq. 3).
Info6 OdometryInformation(const OdometryNoise& n, double distance) {
  const double st = n.translation + n.translation_per_metre * distance;
  const double sr = n.rotation + n.rotation_per_metre * distance;
  Eigen::Matrix<double, 6, 1> over_rotation_vector;
  over_rotation_vector << 1 / (st * st), 1 / (st * st), 1 / (st * st), 1 / (sr * sr), 1 / (sr * sr),
      1 / (sr * sr);
  return ToG2oInformation(over_rotation_vector.asDiagonal().toDenseMatrix());
}

}  // namespace

Info6 IcpEdgeInformation(const IcpResult& r, double effective) {
  Info6 info = r.information * (effective / std::max<double>(1.0, double(r.correspondences)));
  info = 0.5 * (info + info.transpose()).eval();
  const double floor = 1e-6 * std::max(1.0, info.diagonal().maxCoeff());
  info.diagonal().array() += floor;
  return ToG2oInformation(info);
}

namespace {

bool Finite(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }

// Keeps the rotation orthonormal after products of many float-derived transforms.
Eigen::Isometry3d Normalized(const Eigen::Isometry3d& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(t.rotation()).normalized().toRotationMatrix();
  out.translation() = t.translation();
  return out;
}

// The submap of keyframes [first, last] (clamped to [0, count)) in the frame of `frame`;
// cloud(k) gives keyframe k's cloud, used before the next call.
template <class CloudOf>
std::vector<msgs::Point> Submap(const PoseGraph3D& graph, int count, int first, int last, int frame,
                                CloudOf&& cloud) {
  std::vector<msgs::Point> out;
  const Eigen::Isometry3d to_frame = graph.Estimate(frame).inverse();
  const int end = std::min(last, count - 1);
  for (int k = std::max(0, first); k <= end; ++k) {
    const Eigen::Isometry3d t = to_frame * graph.Estimate(k);
    const Eigen::Matrix3f r = t.rotation().cast<float>();
    const Eigen::Vector3f o = t.translation().cast<float>();
    for (msgs::Point p : cloud(k)) {
      const Eigen::Vector3f q = r * Eigen::Vector3f(p.x, p.y, p.z) + o;
      p.x = q.x();
      p.y = q.y();
      p.z = q.z();
      out.push_back(p);
    }
  }
  return out;
}

}  // namespace

std::vector<msgs::Point> KeyframeSubmap(const PoseGraph3D& graph,
                                        const std::vector<MapBuilder::Keyframe>& keyframes,
                                        int first, int last, int frame) {
  return Submap(graph, int(keyframes.size()), first, last, frame,
                [&](int k) -> const std::vector<msgs::Point>& {
                  if (keyframes[size_t(k)].spilled)
                    throw std::invalid_argument("KeyframeSubmap: keyframe " +
                                                std::to_string(keyframes[size_t(k)].id) +
                                                " is spilled; pass its MapBuilder");
                  return keyframes[size_t(k)].cloud;
                });
}

std::vector<msgs::Point> KeyframeSubmap(const PoseGraph3D& graph, MapBuilder& map, int first,
                                        int last, int frame) {
  return Submap(graph, int(map.keyframes().size()), first, last, frame,
                [&](int k) -> const std::vector<msgs::Point>& { return map.Cloud(size_t(k)); });
}

bool VerifiedMatch(const IcpResult& r, const Eigen::Isometry3d& guess, double min_fitness,
                   double max_rmse, double max_correction) {
  const double correction = (guess.inverse() * r.t_target_source).translation().norm();
  return r.usable() && r.fitness >= min_fitness && r.inlier_rmse <= max_rmse &&
         correction <= max_correction;
}

MapperConfig::MapperConfig() {
  icp_edges.cloud.voxel_size = 0.25;
  icp_edges.icp.max_correspondence_distance = 1.0;
  loops.coarse_cloud.voxel_size = 0.6;
  loops.coarse_cloud.normal_radius = 2.0;
  loops.coarse_icp.max_correspondence_distance = 3.0;
  loops.coarse_icp.kernel_scale = 0.5;
  loops.coarse_icp.max_translation_change = 20.0;
  loops.fine_icp.max_correspondence_distance = 0.5;
}

std::string Validate(const MapperConfig& c) {
  std::ostringstream out;
  base::AppendPrefixed(out, "keyframes.", Validate(c.keyframes));
  base::AppendPrefixed(out, "icp_edges.cloud.", Validate(c.icp_edges.cloud));
  base::AppendPrefixed(out, "icp_edges.icp.", Validate(c.icp_edges.icp));
  base::AppendPrefixed(out, "loops.candidates.", Validate(c.loops.candidates));
  base::AppendPrefixed(out, "loops.coarse_cloud.", Validate(c.loops.coarse_cloud));
  base::AppendPrefixed(out, "loops.coarse_icp.", Validate(c.loops.coarse_icp));
  base::AppendPrefixed(out, "loops.fine_icp.", Validate(c.loops.fine_icp));
  base::AppendPrefixed(out, "optimizer.", c.optimizer.Validate());
  base::AppendPrefixed(out, "map.", Validate(c.map));
  const auto& o = c.odometry;
  if (!(o.translation > 0)) base::AddViolation(out, "odometry.translation", o.translation, "> 0");
  if (!(o.rotation > 0)) base::AddViolation(out, "odometry.rotation", o.rotation, "> 0");
  if (!(o.translation_per_metre >= 0))
    base::AddViolation(out, "odometry.translation_per_metre", o.translation_per_metre, ">= 0");
  if (!(o.rotation_per_metre >= 0))
    base::AddViolation(out, "odometry.rotation_per_metre", o.rotation_per_metre, ">= 0");
  const auto& e = c.icp_edges;
  if (!(e.min_fitness >= 0 && e.min_fitness <= 1))
    base::AddViolation(out, "icp_edges.min_fitness", e.min_fitness, "0 <= min_fitness <= 1");
  if (!(e.max_rmse > 0)) base::AddViolation(out, "icp_edges.max_rmse", e.max_rmse, "max_rmse > 0");
  if (e.submap_keyframes < 1)
    base::AddViolation(out, "icp_edges.submap_keyframes", e.submap_keyframes,
                       "submap_keyframes >= 1");
  if (!(e.effective_correspondences > 0))
    base::AddViolation(out, "icp_edges.effective_correspondences", e.effective_correspondences,
                       "> 0");
  const auto& l = c.loops;
  if (l.submap_neighbours < 0)
    base::AddViolation(out, "loops.submap_neighbours", l.submap_neighbours, ">= 0");
  if (!(l.min_fitness >= 0 && l.min_fitness <= 1))
    base::AddViolation(out, "loops.min_fitness", l.min_fitness, "0 <= min_fitness <= 1");
  if (!(l.max_rmse > 0)) base::AddViolation(out, "loops.max_rmse", l.max_rmse, "max_rmse > 0");
  if (!(l.max_correction > 0))
    base::AddViolation(out, "loops.max_correction", l.max_correction, "max_correction > 0");
  if (!(l.max_correction_per_metre >= 0))
    base::AddViolation(out, "loops.max_correction_per_metre", l.max_correction_per_metre, ">= 0");
  if (!(l.kernel_delta > 0))
    base::AddViolation(out, "loops.kernel_delta", l.kernel_delta, "kernel_delta > 0");
  if (l.cooldown_keyframes < 0)
    base::AddViolation(out, "loops.cooldown_keyframes", l.cooldown_keyframes, ">= 0");
  return out.str();
}

struct Mapper::State {
  PoseGraph3D graph;
  MapBuilder map;
  KeyframeSelector selector;
  std::vector<KeyframePlace> places;
  std::vector<int64_t> stamps;
  std::vector<Eigen::Isometry3d> odometry;  // the keyframes' odometry poses
  Eigen::Isometry3d last_odometry = Eigen::Isometry3d::Identity();
  int edges_since_optimize = 0;
  int cooldown = 0;

  State(const MapperConfig& c) : map(c.map), selector(c.keyframes) {}
};

namespace {
const MapperConfig& Checked(const MapperConfig& config) {
  if (const auto error = Validate(config); !error.empty()) throw std::invalid_argument(error);
  return config;
}
}  // namespace

Mapper::Mapper(const MapperConfig& config)
    : config_(Checked(config)), state_(std::make_unique<State>(config_)) {}

Mapper::~Mapper() = default;

MapperStep Mapper::Add(int64_t stamp_ns, const Eigen::Isometry3d& odom_sensor,
                       std::span<const msgs::Point> cloud) {
  if (!Finite(odom_sensor))
    throw std::invalid_argument("Mapper::Add: the odometry pose is not finite");
  State& s = *state_;
  MapperStep step;
  ++stats_.revolutions;
  s.last_odometry = odom_sensor;
  if (!s.selector.Accept(stamp_ns, odom_sensor)) return step;
  step.keyframe = true;
  const auto index = static_cast<uint32_t>(s.places.size());
  const int id = static_cast<int>(index);

  auto t0 = Clock::now();
  PreparedCloud prepared(cloud, config_.icp_edges.cloud, Prepare::kPointsOnly);
  Eigen::Isometry3d estimate = odom_sensor;  // the first keyframe: map frame = odometry frame
  double travelled = 0;
  if (index > 0) {
    const Eigen::Isometry3d odom_delta = Normalized(s.odometry.back().inverse() * odom_sensor);
    travelled = s.places.back().travelled + odom_delta.translation().norm();
    const Eigen::Isometry3d previous = s.graph.Estimate(id - 1);
    Eigen::Isometry3d delta = odom_delta;
    if (config_.use_icp) {
      // Sec. 5.2: ICP between consecutive keyframes, the odometry as the initial guess.
      // Against a local map of the last keyframes (in the previous one's frame): denser and
      // wider than one scan, so that the ring pattern of a single revolution does not bias
      // the match (docs/mapping.md).
      const PreparedCloud target(
          KeyframeSubmap(s.graph, s.map, id - config_.icp_edges.submap_keyframes, id - 1, id - 1),
          config_.icp_edges.cloud, Prepare::kTreeAndNormals);
      const IcpResult r = Align(target, prepared, odom_delta, config_.icp_edges.icp);
      step.icp_status = r.status;
      const bool usable = r.usable() && r.fitness >= config_.icp_edges.min_fitness &&
                          r.inlier_rmse <= config_.icp_edges.max_rmse;
      if (usable) {
        delta = Normalized(r.t_target_source);
        step.icp_edge = true;
        ++stats_.icp_edges;
        estimate = Normalized(previous * delta);
        s.graph.AddVertex(id, estimate);
        s.graph.AddEdge(id - 1, id, delta,
                        IcpEdgeInformation(r, config_.icp_edges.effective_correspondences));
      } else {
        ++stats_.odometry_only;
      }
    }
    if (!step.icp_edge) {
      estimate = Normalized(previous * odom_delta);
      s.graph.AddVertex(id, estimate);
    }
    s.graph.AddEdge(id - 1, id, odom_delta,
                    OdometryInformation(config_.odometry, odom_delta.translation().norm()));
    s.edges_since_optimize += 1 + step.icp_edge;
  } else {
    s.graph.AddVertex(id, estimate, /*fixed=*/true);
  }
  stats_.icp_seconds += Seconds(t0);
  s.places.push_back({estimate.translation(), travelled});
  s.stamps.push_back(stamp_ns);
  s.odometry.push_back(odom_sensor);
  ++stats_.keyframes;

  t0 = Clock::now();
  s.map.AddKeyframe(static_cast<uint64_t>(id), stamp_ns, estimate, cloud);
  stats_.map_seconds += Seconds(t0);

  if (config_.loops.enabled) {
    if (s.cooldown > 0) {
      --s.cooldown;
    } else {
      t0 = Clock::now();
      step.loops_added = TryLoopClosures(index, &step);
      stats_.loop_seconds += Seconds(t0);
      if (step.loops_added > 0) {
        s.cooldown = config_.loops.cooldown_keyframes;
        Optimize();
        step.optimized = true;
      }
    }
  }
  return step;
}

int Mapper::TryLoopClosures(uint32_t query, MapperStep* step) {
  State& s = *state_;
  const auto candidates = LoopCandidates(s.places, query, config_.loops.candidates);
  step->loop_candidates = static_cast<int>(candidates.size());
  stats_.loop_candidates += step->loop_candidates;
  if (candidates.empty()) return 0;
  const Eigen::Isometry3d query_pose = s.graph.Estimate(static_cast<int>(query));
  // The newest keyframe's cloud is in memory (MapBuilder keeps the last ones resident).
  const std::vector<msgs::Point>& query_cloud = s.map.Cloud(query);
  PreparedCloud source_coarse(query_cloud, config_.loops.coarse_cloud, Prepare::kPointsOnly);
  PreparedCloud source_fine(query_cloud, config_.icp_edges.cloud, Prepare::kPointsOnly);
  for (uint32_t c : candidates) {
    // The submap around the candidate, in the candidate's frame at the current estimates.
    const Eigen::Isometry3d to_candidate = s.graph.Estimate(static_cast<int>(c)).inverse();
    const int n = config_.loops.submap_neighbours;
    const std::vector<msgs::Point> submap = KeyframeSubmap(
        s.graph, s.map, int(c) - n, std::min<int>(int(query) - 1, int(c) + n), int(c));
    const Eigen::Isometry3d guess = Normalized(to_candidate * query_pose);
    // Sec. 5.3: verified by ICP, coarse then fine, from the current estimate.
    const PreparedCloud target_coarse(submap, config_.loops.coarse_cloud, Prepare::kTreeAndNormals);
    const IcpResult coarse = Align(target_coarse, source_coarse, guess, config_.loops.coarse_icp);
    if (!coarse.usable()) {
      ++stats_.loops_rejected;
      continue;
    }
    const PreparedCloud target_fine(submap, config_.icp_edges.cloud, Prepare::kTreeAndNormals);
    const IcpResult fine =
        Align(target_fine, source_fine, coarse.t_target_source, config_.loops.fine_icp);
    const double allowed =
        config_.loops.max_correction + config_.loops.max_correction_per_metre *
                                           (s.places[query].travelled - s.places[c].travelled);
    if (!VerifiedMatch(fine, guess, config_.loops.min_fitness, config_.loops.max_rmse, allowed)) {
      ++stats_.loops_rejected;
      continue;
    }
    s.graph.AddEdge(static_cast<int>(c), static_cast<int>(query), Normalized(fine.t_target_source),
                    IcpEdgeInformation(fine, config_.icp_edges.effective_correspondences),
                    RobustKernel::Cauchy(config_.loops.kernel_delta));
    ++stats_.loops_added;
    ++s.edges_since_optimize;
    return 1;  // one loop edge per keyframe
  }
  return 0;
}

void Mapper::Optimize() {
  State& s = *state_;
  const auto t0 = Clock::now();
  stats_.last_summary = s.graph.Optimize(config_.optimizer);
  ++stats_.optimizations;
  s.edges_since_optimize = 0;
  for (size_t i = 0; i < s.places.size(); ++i) {
    const Eigen::Isometry3d pose = s.graph.Estimate(static_cast<int>(i));
    s.places[i].position = pose.translation();
    s.map.SetPose(i, pose);
  }
  stats_.optimize_seconds += Seconds(t0);
}

Eigen::Isometry3d Mapper::CurrentPose() const {
  const State& s = *state_;
  if (s.places.empty()) return s.last_odometry;
  const int last = static_cast<int>(s.places.size() - 1);
  return Normalized(s.graph.Estimate(last) * (s.odometry.back().inverse() * s.last_odometry));
}

Summary Mapper::Finish() {
  State& s = *state_;
  if (s.edges_since_optimize > 0 && s.graph.NumEdges() > 0) Optimize();
  const auto t0 = Clock::now();
  s.map.Update();
  stats_.map_seconds += Seconds(t0);
  return stats_.last_summary;
}

std::vector<Mapper::KeyframePose> Mapper::Trajectory() const {
  const State& s = *state_;
  std::vector<KeyframePose> out;
  out.reserve(s.places.size());
  for (size_t i = 0; i < s.places.size(); ++i) {
    out.push_back({s.stamps[i], s.graph.Estimate(static_cast<int>(i))});
  }
  return out;
}

const PoseGraph3D& Mapper::graph() const { return state_->graph; }
MapBuilder& Mapper::map_builder() { return state_->map; }

}  // namespace navgraph::mapping
