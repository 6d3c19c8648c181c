#pragma once

// The map-frame pose of paper Sec. 3: dead reckoning corrected by the shape of the
// buildings. A Kalman filter over (x, y, θ, b) in the digital map's frame — b the gyro's
// bias, which the heading updates estimate so that the heading holds across stretches
// without buildings — predicts with the dead-reckoned motion (wheels and gyro) and
// updates with
//   - the heading from the Gaussian map's dominant normals (gaussian_azimuth.hpp), every
//     revolution that has matching walls in range, and
//   - the position from the wall matcher (wall_matcher.hpp, Eq. 1), every `match_every`
//     metres of travel (the paper's 3 m),
// each gated on its Mahalanobis distance. Where no building is in range the pose runs on
// dead reckoning, its covariance growing; the match windows grow with it (3σ), so that
// the first walls after a gap are found again.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "digital_map/digital_map.hpp"
#include "digital_map/model_image.hpp"
#include "digital_map/walls.hpp"
#include "localization/gaussian_azimuth.hpp"
#include "localization/wall_matcher.hpp"
#include "navgraph/base/se2.hpp"
#include "navgraph/msgs/messages.hpp"

namespace navgraph::localization {

struct LocalizerConfig {
  // The start, in the map frame, and its uncertainty (1σ).
  base::Pose2 initial;
  double initial_position_sigma = 1.0;     // [m]
  double initial_heading_sigma_deg = 2.0;  // [deg]
  // Dead reckoning's error growth: σ per metre travelled along and across, and of the
  // heading per metre and per radian turned.
  double odometry_sigma_per_m = 0.03;
  double heading_sigma_deg_per_m = 0.1;
  double heading_sigma_per_rad = 0.02;
  // The gyro's bias: its uncertainty at the start and its random walk [deg/s, deg/s/√s].
  double gyro_bias_sigma_deg_s = 0.2;
  double gyro_bias_walk = 0.002;
  // The match windows follow the filter: the azimuth's at least its match_window_deg and
  // 3σ of the heading, up to max_heading_window_deg; the wall matcher's search at least
  // its search and 3σ of the position, up to max_search.
  double max_heading_window_deg = 20.0;
  double max_search = 15.0;
  // The sensor in the base frame (x ahead, y left) [m] and its yaw [rad].
  double mount_x = 0.0, mount_y = 0.0, mount_yaw = 0.0;
  // A wall match every this much travel [m] (paper Sec. 3.2: 3 m).
  double match_every = 3.0;
  // The map's own error, added to each wall match's covariance (σ on each axis) [m]: a
  // downloaded map's buildings are each a little off, so one match is not the truth.
  double map_sigma = 0.3;
  // Updates farther than this many σ (Mahalanobis) from the prediction are refused.
  double gate_sigma = 4.0;
  GaussianAzimuthConfig azimuth;
  AzimuthMatchConfig azimuth_match;
  WallMatcherConfig matcher;
};

std::string Validate(const LocalizerConfig& config);

// What one revolution did to the pose, for the updates log.
struct LocalizerUpdate {
  enum class Kind { kAzimuth, kWalls };
  Kind kind = Kind::kAzimuth;
  int64_t stamp_ns = 0;
  bool accepted = false;
  std::string reason;  // why not, when not accepted
  double score = 0.0;  // azimuth: pairs matched; walls: Eq. 1 at the best offset
  Eigen::Vector3d correction = Eigen::Vector3d::Zero();  // applied to (x, y, θ)
  double mahalanobis = 0.0;
};

class Localizer {
 public:
  // Keeps a reference to `map` (its walls near the pose) and owns the model image.
  Localizer(const digital_map::DigitalMap& map, digital_map::ModelImage model,
            LocalizerConfig config);

  // Dead reckoning: the odometry frame's pose of the base at `stamp_ns`. The first call
  // only sets the reference; each next one moves the estimate by the motion since the last.
  void Predict(int64_t stamp_ns, const base::Pose2& odometry);

  // One revolution's static cloud (ground and people removed), in the sensor frame at the
  // pose last predicted. Returns the updates it tried, in order.
  std::vector<LocalizerUpdate> Correct(int64_t stamp_ns, std::span<const msgs::Point> cloud);

  const base::Pose2& pose() const { return pose_; }
  // Of (x, y, θ, b): metres, radians, radians per second.
  const Eigen::Matrix4d& covariance() const { return covariance_; }
  double gyro_bias() const { return bias_; }  // [rad/s], as estimated
  const digital_map::ModelImage& model() const { return model_; }
  double distance() const { return distance_; }

 private:
  // The windows of this revolution's matches, grown with the covariance.
  AzimuthMatchConfig HeadingWindow() const;
  WallMatcherConfig Search() const;
  // The Kalman update z − h(x) = innovation, H its Jacobian, R its covariance; gated.
  void Update(const Eigen::MatrixXd& H, const Eigen::MatrixXd& R, const Eigen::VectorXd& innovation,
              LocalizerUpdate& out);

  const digital_map::DigitalMap& map_;
  digital_map::ModelImage model_;
  digital_map::WallIndex walls_;
  LocalizerConfig config_;
  base::Pose2 pose_;
  double bias_ = 0.0;
  Eigen::Matrix4d covariance_ = Eigen::Matrix4d::Zero();
  std::optional<base::Pose2> last_odometry_;
  int64_t last_stamp_ns_ = 0;
  double distance_ = 0.0;
  double distance_at_match_ = -1e9;
};

}  // namespace navgraph::localization
