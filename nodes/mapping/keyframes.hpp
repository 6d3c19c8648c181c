#pragma once

// Keyframes of the pose graph and loop-closure candidates (paper Sec. 5.1 and 5.3): a new
// pose-graph node every so much travelled distance or rotation, and, for a new keyframe,
// the earlier keyframes near it in the current estimate that the robot left long enough
// ago to count as a revisit. docs/mapping.md.
//
// Thread-compatible.

#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace navgraph::mapping {

struct KeyframeConfig {
  // A new keyframe when the odometry has moved this far since the last one [m] ...
  double min_distance = 2.0;
  // ... or turned this much [rad] (10°) ...
  double min_rotation = 0.17453292519943295;
  // ... or this much sensor time has passed [s] with any motion at all; 0 = never.
  double max_interval = 0.0;
};

std::string Validate(const KeyframeConfig& config);

class KeyframeSelector {
 public:
  explicit KeyframeSelector(const KeyframeConfig& config = {});  // throws std::invalid_argument

  // True when pose (the odometry's, any fixed frame) at stamp makes a new keyframe; the
  // first call always does. Updates the reference on true.
  bool Accept(int64_t stamp_ns, const Eigen::Isometry3d& pose);
  void Reset() { has_last_ = false; }

 private:
  KeyframeConfig config_;
  bool has_last_ = false;
  int64_t last_stamp_ = 0;
  Eigen::Isometry3d last_ = Eigen::Isometry3d::Identity();
};

struct LoopCandidateConfig {
  // Earlier keyframes within this distance of the new one, in the current estimate [m].
  double search_radius = 10.0;
  // The robot must have travelled at least this far since the earlier keyframe [m]: nearer
  // ones are the chain of ICP edges, not a revisit.
  double min_travel = 30.0;
  // At most this many candidates per keyframe, nearest first [count].
  int max_candidates = 3;
  // Candidates closer together than this along the path are one [m]: one of them is
  // enough, the others take ICP time without adding information.
  double min_spacing = 3.0;
};

std::string Validate(const LoopCandidateConfig& config);

// One keyframe as the candidate search sees it.
struct KeyframePlace {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // current estimate, map frame [m]
  double travelled = 0.0;  // odometry path length from the first keyframe to it [m]
};

// The loop-closure candidates of keyframes[query] among keyframes[0 .. query): indices,
// nearest first. The search is linear in the number of keyframes (thousands per run: a
// fraction of a millisecond, far below the ICP that verifies each candidate).
std::vector<uint32_t> LoopCandidates(std::span<const KeyframePlace> keyframes, uint32_t query,
                                     const LoopCandidateConfig& config);

}  // namespace navgraph::mapping
