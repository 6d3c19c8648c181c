#pragma once

// Automatic 3D map construction (paper Sec. 5): keyframes every so much travel, ICP edges
// between consecutive keyframes with the odometry as the initial guess (Sec. 5.2), loop
// closures verified by ICP where the robot revisits a region (Sec. 5.3), the pose graph
// optimised by Gauss–Newton on its sparse information matrix (Sec. 5.1, Eq. 3–9), and the
// human-free static clouds accumulated at the optimised poses (Sec. 2.3). The
// mapping.mapper node runs it on every revolution; docs/mapping.md.
//
// Thread-compatible.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mapping/icp.hpp"
#include "mapping/keyframes.hpp"
#include "mapping/map_builder.hpp"
#include "mapping/pose_graph.hpp"
#include "navgraph/msgs/messages.hpp"

namespace navgraph::mapping {

struct OdometryNoise {
  // σ of an odometry edge's translation: fixed plus per metre travelled [m], [m/m].
  double translation = 0.02;
  double translation_per_metre = 0.02;
  // σ of its rotation: fixed plus per metre travelled [rad], [rad/m].
  double rotation = 0.005;
  double rotation_per_metre = 0.005;
};

struct IcpEdgeConfig {
  CloudConfig cloud;  // how keyframes are prepared for ICP
  IcpConfig icp;      // consecutive keyframes, from the odometry guess
  // An ICP edge needs this share of the source with a correspondence, and at most this
  // RMS residual [m]; otherwise the odometry edge alone links the keyframes.
  double min_fitness = 0.5;
  double max_rmse = 0.15;
  // ICP's information treats every correspondence as independent, which makes it
  // hundreds of times too confident. It is rescaled to this many effective
  // correspondences (its shape — the weak directions — is kept).
  double effective_correspondences = 100.0;
  // The target is a local map of this many last keyframes [count] (1 = scan to scan).
  int submap_keyframes = 5;
};

struct LoopClosureConfig {
  bool enabled = true;
  LoopCandidateConfig candidates;
  // The target is a submap of the candidate keyframe and this many keyframes on each side
  // of it, at their current estimates [count].
  int submap_neighbours = 2;
  // Coarse then fine ICP from the current estimate (drift of up to a few metres).
  CloudConfig coarse_cloud;  // voxel 0.6 m
  IcpConfig coarse_icp;      // correspondences within 3 m
  IcpConfig fine_icp;        // 0.5 m
  double min_fitness = 0.4;
  double max_rmse = 0.12;
  // The verified correction to the current estimate may be at most this plus this share
  // of the path travelled since the candidate [m], [m/m]: a larger one is a false match.
  double max_correction = 1.0;
  double max_correction_per_metre = 0.02;
  // Cauchy kernel δ of loop edges [√χ²]: a wrong one that got through cannot wreck the map.
  double kernel_delta = 1.0;
  // At most one loop edge per keyframe; after one, skip this many keyframes [count].
  int cooldown_keyframes = 2;
};

struct MapperConfig {
  KeyframeConfig keyframes;
  OdometryNoise odometry;
  IcpEdgeConfig icp_edges;
  bool use_icp = true;  // false: odometry edges only (the dead-reckoning baseline)
  LoopClosureConfig loops;
  OptimizerOptions optimizer;
  MapBuilderConfig map;
  MapperConfig();  // the defaults documented above (sets the ICP sub-configs)
};

std::string Validate(const MapperConfig& config);

struct MapperStep {
  bool keyframe = false;
  IcpStatus icp_status = IcpStatus::kTooFewPoints;  // of the edge to the previous keyframe
  bool icp_edge = false;                            // ICP made the edge (else odometry alone)
  int loop_candidates = 0;
  int loops_added = 0;
  bool optimized = false;
};

struct MapperStats {
  int revolutions = 0;
  int keyframes = 0;
  int icp_edges = 0;
  int odometry_only = 0;  // keyframe links where ICP was rejected
  int loop_candidates = 0;
  int loops_added = 0;
  int loops_rejected = 0;
  int optimizations = 0;
  double icp_seconds = 0, loop_seconds = 0, optimize_seconds = 0, map_seconds = 0;
  Summary last_summary;  // of the last optimisation
};

// ICP's information (icp.hpp: over [δt; δθ], every correspondence independent) rescaled
// to `effective` correspondences, symmetrised, floored to positive definite (a degenerate
// direction keeps a tiny weight), and converted to g2o's error (D·Ω·D): the information
// of an ICP edge of the pose graph.
Eigen::Matrix<double, 6, 6> IcpEdgeInformation(const IcpResult& result, double effective);

// A registration verified as a loop-closure or inter-run edge (Sec. 5.3): usable (icp.hpp),
// at least min_fitness of the source matched, at most max_rmse [m] residual, and moved at
// most max_correction [m] from the guess it started at (a larger move is a false match).
bool VerifiedMatch(const IcpResult& result, const Eigen::Isometry3d& guess, double min_fitness,
                   double max_rmse, double max_correction);

// The clouds of keyframes [first, last] (clamped to the vector) in the frame of keyframe
// `frame`, at the graph's current estimates; vertex id k is keyframes[k].
std::vector<msgs::Point> KeyframeSubmap(const PoseGraph3D& graph,
                                        const std::vector<MapBuilder::Keyframe>& keyframes,
                                        int first, int last, int frame);
// The same from a map builder's keyframes, spilled ones read back.
std::vector<msgs::Point> KeyframeSubmap(const PoseGraph3D& graph, MapBuilder& map, int first,
                                        int last, int frame);

class Mapper {
 public:
  explicit Mapper(const MapperConfig& config = {});  // throws std::invalid_argument
  ~Mapper();

  // One revolution: its stamp, the sensor's pose by odometry (any fixed frame) and its
  // static (human-free) cloud in the sensor frame. Makes a keyframe when the odometry has
  // moved enough. Non-finite poses are rejected (std::invalid_argument).
  MapperStep Add(int64_t stamp_ns, const Eigen::Isometry3d& odom_sensor,
                 std::span<const msgs::Point> cloud);

  // The sensor's pose in the map frame at the last Add: the last keyframe's estimate and
  // the odometry since. The map frame is the odometry frame at the first keyframe.
  Eigen::Isometry3d CurrentPose() const;

  // Optimises once more (when edges came since) and brings the map to the final poses.
  Summary Finish();

  struct KeyframePose {
    int64_t stamp_ns = 0;
    Eigen::Isometry3d pose;  // sensor in the map frame
  };
  std::vector<KeyframePose> Trajectory() const;
  const PoseGraph3D& graph() const;
  MapBuilder& map_builder();
  const MapperStats& stats() const { return stats_; }
  const MapperConfig& config() const { return config_; }

 private:
  struct State;
  int TryLoopClosures(uint32_t query, MapperStep* step);
  void Optimize();

  MapperConfig config_;
  std::unique_ptr<State> state_;
  MapperStats stats_;
};

}  // namespace navgraph::mapping
