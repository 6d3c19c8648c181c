#pragma once

// Coarse global alignment of two maps that share territory but not a frame (merging the
// partial maps of several runs, paper Sec. 2.3, 6.2; docs/mapping-merge.md): FPFH
// descriptors (Rusu, Blodow, Beetz, ICRA 2009; PCL's FPFHEstimationOMP) on the
// non-horizontal surfaces of both maps, mutual nearest neighbours in descriptor space, a
// RANSAC over 4-DOF hypotheses — x, y, z and yaw — each made from two correspondences, and
// the best-supported hypotheses verified by the geometric overlap of the two maps.
//
// Why 4 DOF and not PCL's 6-DOF SampleConsensusPrerejective: every mapping run's frame is
// its odometry frame at the first keyframe, whose z axis is the gravity's up to within the
// roll/pitch of the start (< 1° on a road). Two samples make a hypothesis instead of
// three, so with an inlier share w of the correspondences RANSAC needs ≈ 1/w² rather than
// 1/w³ draws, which on city maps (w ≈ 1–3 %, repeated façades) is the difference between
// finding the alignment and not. The residual roll/pitch is left to the ICP that refines
// the result.
//
// Stateless; safe to call from several threads. The RANSAC is seeded (deterministic).

#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <string>

namespace navgraph::mapping {

struct GlobalRegistrationConfig {
  // Both clouds are downsampled to this voxel [m] and given PCA normals (k nearest within
  // normal_radius), which are the surface the descriptors are computed on.
  double voxel_size = 0.5;
  int normal_neighbors = 15;
  double normal_radius = 1.5;
  // Descriptors are computed at one keypoint per keypoint_voxel [m], on surfaces whose
  // normal is at most max_normal_z from horizontal (façades, poles, parked cars — the
  // ground is alike everywhere), over a sphere of feature_radius [m].
  double keypoint_voxel = 1.0;
  double max_normal_z = 0.7;
  double feature_radius = 4.0;
  // Only mutual nearest neighbours in descriptor space are correspondences.
  bool mutual = true;
  // RANSAC: a correspondence is an inlier of a hypothesis within inlier_distance [m]. The
  // two sampled correspondences must lie min_pair_distance [m] apart (horizontally) in the
  // source, and their distances in source and target agree within inlier_distance
  // (prerejection). max_iterations draws, every one scored (no early stop: a wrong
  // hypothesis with many inliers would end it). At an inlier share w a draw is good with
  // probability w²: 10⁶ draws find one at w = 0.3 % with probability 1 − e⁻⁹.
  double inlier_distance = 1.0;
  double min_pair_distance = 3.0;
  int max_iterations = 1000000;
  uint64_t seed = 1;
  // Verification: the verify_hypotheses best-supported distinct hypotheses are refit and
  // ranked by the share of source keypoints within verify_distance [m] of the target.
  int verify_hypotheses = 200;
  double verify_distance = 0.5;
  // A result needs this many correspondence inliers and this overlap, else it is reported
  // as failed.
  int min_inliers = 6;
  double min_overlap = 0.3;
  // ... and a clear winner: a distinct alignment (≥ inlier_distance or 2° away) whose
  // overlap reaches this share of the best's makes the result ambiguous, a failure.
  double max_ambiguity = 0.95;
};

// "" if valid, else one "<field> = <value>. Violated constraint: ..." line per problem.
std::string Validate(const GlobalRegistrationConfig& config);

struct GlobalRegistrationResult {
  bool ok = false;
  std::string message;  // why not ok
  Eigen::Isometry3d t_target_source = Eigen::Isometry3d::Identity();
  int target_keypoints = 0, source_keypoints = 0;  // with a finite descriptor
  int correspondences = 0;
  int inliers = 0;     // of the best hypothesis, after its least-squares refit
  int hypotheses = 0;  // made: draws that passed the prerejection
  int hypotheses_verified = 0;
  double overlap = 0.0;            // of the result: share of source keypoints on the target
  double runner_up_overlap = 0.0;  // of the next best distinct hypothesis (ambiguity)
  double seconds = 0.0;
};

// Aligns `source` to `target` with no initial guess (t_target_source maps source points
// into the target's frame). Non-finite points are skipped. Throws std::invalid_argument
// for an invalid config; too few points or inliers is a result with ok = false.
GlobalRegistrationResult GlobalRegister(std::span<const Eigen::Vector3f> target,
                                        std::span<const Eigen::Vector3f> source,
                                        const GlobalRegistrationConfig& config = {});

}  // namespace navgraph::mapping
