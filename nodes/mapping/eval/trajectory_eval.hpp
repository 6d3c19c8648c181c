#pragma once

// Trajectory metrics of a mapping run against the simulator's ground truth, as evo
// (github.com/MichaelGrupp/evo) and the KITTI odometry benchmark compute them; the
// definitions, and how ours relate to evo's, are in docs/mapping-eval.md. Paper Sec. 5
// builds the large 3D map from the optimised pose graph; these numbers say how far its
// poses are from the true ones.
//
//  1. Association: every estimated pose gets the true pose at its stamp, interpolated
//     (linear position, slerp orientation) between the two truth samples around it when
//     they are at most max_interpolation_gap apart, else the nearest truth sample within
//     max_time_difference; estimated poses without either are left out (counted).
//  2. Alignment: none (the mapping frame is the truth's frame: our runs start at the
//     true start pose), the first pose (T = Q_0 P_0^-1), or SE(3) Umeyama (least squares
//     over all positions, no scale; evo's --align).
//  3. ATE: |t(Q_i^-1 T P_i)| per pose — evo's APE "translation part" — with RMSE, mean,
//     median, std, max, also as % of the truth's path length; the rotation angle of the
//     same error in degrees.
//  4. RPE per frame: E_i = (Q_i^-1 Q_{i+1})^-1 (P_i^-1 P_{i+1}) for consecutive associated
//     poses (evo rpe, delta 1 frame): translation [m] and rotation [deg] statistics.
//  5. RPE over distances (KITTI devkit): for every first pose i and every segment length
//     d, the first j whose travelled distance along the truth from i is ≥ d; the error
//     E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j) gives |t(E)| / d [%] and angle(E) / d [deg/m],
//     averaged over the segments.
//
// Thread-compatible: the functions keep no state.

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "io/tum.hpp"
#include "mapping/eval/eval_stats.hpp"

namespace navgraph::mapping {

enum class Alignment {
  kNone,   // the estimate is in the truth's frame already
  kFirst,  // T = Q_0 P_0^-1: the first poses coincide
  kSe3,    // Umeyama without scale over all associated positions
};
// "none", "first", "se3"; ParseAlignment returns nullopt for anything else.
const char* AlignmentName(Alignment a);
std::optional<Alignment> ParseAlignment(const std::string& name);

struct TrajectoryEvalConfig {
  // [s] an estimated pose may be matched to the nearest truth sample at most this far in
  // time (when it cannot be interpolated).
  double max_time_difference = 0.01;
  // Interpolate the truth at the estimate's stamp (linear position, slerp orientation)
  // when the truth samples around it are at most max_interpolation_gap apart [s]. The
  // simulator writes 100 Hz; 0.05 s tolerates a few lost samples.
  bool interpolate = true;
  double max_interpolation_gap = 0.05;
  Alignment alignment = Alignment::kNone;
  // Segment lengths of the KITTI-style RPE [m].
  std::vector<double> rpe_distances = {10.0, 100.0};
  // Every rpe_step-th pose starts a segment (KITTI's devkit uses 10 at 10 Hz = 1 s).
  int rpe_step = 1;
  // Stamps at which a new run begins (increasing), when the trajectory is several runs'
  // (a merged map's): no RPE pair or segment spans a run's start, and the path length
  // does not bridge the gap. Empty: one run.
  std::vector<int64_t> run_starts_ns;
  // A pose is "lost" when its ATE translation is above this [m] (localization issue: "never
  // lost: no stretch of 10 s with more than 2 m of error").
  double lost_threshold = 2.0;
};

// "" if usable, else one "<field> = <value>. Violated constraint: <constraint>" per line.
std::string Validate(const TrajectoryEvalConfig& config);

// The true pose at `stamp_ns` as TrajectoryEvalConfig describes (truth sorted by stamp);
// nullopt when there is none.
std::optional<io::TrajectoryPoint> TruthAt(std::span<const io::TrajectoryPoint> truth,
                                           int64_t stamp_ns, const TrajectoryEvalConfig& config);

// Pose i of the estimate with its true pose; `interpolated` false when the nearest sample
// was taken.
struct AssociatedPose {
  size_t estimate_index = 0;
  Eigen::Isometry3d estimate = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  int64_t stamp_ns = 0;
  bool interpolated = false;
};
std::vector<AssociatedPose> Associate(std::span<const io::TrajectoryPoint> estimate,
                                      std::span<const io::TrajectoryPoint> truth,
                                      const TrajectoryEvalConfig& config);

// The rigid transform T minimising sum |dst_i - T src_i|^2 (Umeyama 1991, without scale,
// as evo's align). Needs ≥ 3 non-collinear points for a unique rotation; with fewer, or
// degenerate ones, it returns the least-squares translation with the identity rotation
// and *degenerate = true.
Eigen::Isometry3d UmeyamaAlignment(std::span<const Eigen::Vector3d> src,
                                   std::span<const Eigen::Vector3d> dst,
                                   bool* degenerate = nullptr);

struct SegmentRpe {
  double distance = 0.0;             // [m] segment length
  size_t segments = 0;               // 0 when the trajectory is shorter than the distance
  double translation_percent = 0.0;  // mean |t(E)| / d × 100
  double rotation_deg_per_m = 0.0;   // mean angle(E) / d
  ErrorStats translation;            // |t(E)| [m]
};

struct TrajectoryEvalResult {
  bool ok = false;
  std::string message;  // why not ok (too few associated poses, invalid config)
  size_t estimate_poses = 0;
  size_t truth_poses = 0;
  size_t associated = 0;
  size_t interpolated = 0;           // of `associated`
  size_t unmatched = 0;              // estimate poses without a true pose
  double truth_path_length = 0.0;    // [m] of the whole truth file
  double matched_path_length = 0.0;  // [m] along the associated true poses
  double duration = 0.0;             // [s] first to last associated stamp
  Alignment alignment = Alignment::kNone;
  Eigen::Isometry3d alignment_transform = Eigen::Isometry3d::Identity();  // T, truth ← est.
  bool alignment_degenerate = false;
  ErrorStats ate_translation;            // [m]
  double ate_rmse_percent = 0.0;         // ATE RMSE / matched path length × 100
  ErrorStats ate_rotation;               // [deg]
  ErrorStats rpe_translation;            // per frame [m]
  ErrorStats rpe_rotation;               // per frame [deg]
  std::vector<SegmentRpe> rpe_segments;  // one per config.rpe_distances
  std::vector<double> ate_errors;        // [m] per associated pose (for plots)
  // Time with the ATE translation above config.lost_threshold [s]: in all, and the longest
  // stretch (from the pose before the first such pose to the last, within one run).
  double lost_threshold = 0.0;  // [m], the config's
  double lost_seconds = 0.0;
  double longest_lost_seconds = 0.0;
};

double PathLength(std::span<const io::TrajectoryPoint> trajectory);

// Associates, aligns and scores. Not ok (with a message) for an invalid config or fewer
// than 2 associated poses; alignment kSe3 with fewer than 3 falls back as
// UmeyamaAlignment says.
TrajectoryEvalResult EvaluateTrajectory(std::span<const io::TrajectoryPoint> estimate,
                                        std::span<const io::TrajectoryPoint> truth,
                                        const TrajectoryEvalConfig& config = {});

}  // namespace navgraph::mapping
