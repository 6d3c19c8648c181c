#include "localization/localizer.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "navgraph/base/angle.hpp"
#include "navgraph/base/violation.hpp"

namespace navgraph::localization {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace

std::string Validate(const LocalizerConfig& c) {
  std::ostringstream e;
  if (!(std::isfinite(c.initial.x) && std::isfinite(c.initial.y) && std::isfinite(c.initial.theta)))
    base::AddViolation(e, "initial", "non-finite", "a finite pose");
  if (!(c.initial_position_sigma > 0.0))
    base::AddViolation(e, "initial_position_sigma", c.initial_position_sigma,
                       "initial_position_sigma > 0");
  if (!(c.initial_heading_sigma_deg > 0.0))
    base::AddViolation(e, "initial_heading_sigma_deg", c.initial_heading_sigma_deg,
                       "initial_heading_sigma_deg > 0");
  if (!(c.odometry_sigma_per_m >= 0.0))
    base::AddViolation(e, "odometry_sigma_per_m", c.odometry_sigma_per_m,
                       "odometry_sigma_per_m >= 0");
  if (!(c.heading_sigma_deg_per_m >= 0.0))
    base::AddViolation(e, "heading_sigma_deg_per_m", c.heading_sigma_deg_per_m,
                       "heading_sigma_deg_per_m >= 0");
  if (!(c.heading_sigma_per_rad >= 0.0))
    base::AddViolation(e, "heading_sigma_per_rad", c.heading_sigma_per_rad,
                       "heading_sigma_per_rad >= 0");
  if (!(c.gyro_bias_sigma_deg_s > 0.0))
    base::AddViolation(e, "gyro_bias_sigma_deg_s", c.gyro_bias_sigma_deg_s,
                       "gyro_bias_sigma_deg_s > 0");
  if (!(c.gyro_bias_walk >= 0.0))
    base::AddViolation(e, "gyro_bias_walk", c.gyro_bias_walk, "gyro_bias_walk >= 0");
  if (!(c.max_heading_window_deg >= c.azimuth_match.match_window_deg))
    base::AddViolation(e, "max_heading_window_deg", c.max_heading_window_deg,
                       "max_heading_window_deg >= azimuth_match.match_window_deg");
  if (!(c.max_search >= c.matcher.search))
    base::AddViolation(e, "max_search", c.max_search, "max_search >= matcher.search");
  if (!(c.match_every > 0.0))
    base::AddViolation(e, "match_every", c.match_every, "match_every > 0");
  if (!(c.map_sigma >= 0.0)) base::AddViolation(e, "map_sigma", c.map_sigma, "map_sigma >= 0");
  if (!(c.gate_sigma > 0.0)) base::AddViolation(e, "gate_sigma", c.gate_sigma, "gate_sigma > 0");
  base::AppendPrefixed(e, "azimuth.", Validate(c.azimuth));
  base::AppendPrefixed(e, "azimuth_match.", Validate(c.azimuth_match));
  base::AppendPrefixed(e, "matcher.", Validate(c.matcher));
  return e.str();
}

Localizer::Localizer(const digital_map::DigitalMap& map, digital_map::ModelImage model,
                     LocalizerConfig config)
    : map_(map), model_(std::move(model)), walls_(map), config_(std::move(config)) {
  if (const std::string e = Validate(config_); !e.empty()) throw std::invalid_argument(e);
  pose_ = config_.initial;
  const double sp = config_.initial_position_sigma, sh = config_.initial_heading_sigma_deg * kDeg;
  const double sb = config_.gyro_bias_sigma_deg_s * kDeg;
  covariance_ = Eigen::Vector4d(sp * sp, sp * sp, sh * sh, sb * sb).asDiagonal();
}

void Localizer::Predict(int64_t stamp_ns, const base::Pose2& odometry) {
  if (!last_odometry_) {
    last_odometry_ = odometry;
    last_stamp_ns_ = stamp_ns;
    return;
  }
  // The motion since the last pose, in the base frame, applied to the estimate: the
  // heading less the gyro's bias over the interval.
  base::Pose2 delta = base::Compose(base::Inverse(*last_odometry_), odometry);
  last_odometry_ = odometry;
  const double dt = std::max(0.0, static_cast<double>(stamp_ns - last_stamp_ns_) * 1e-9);
  last_stamp_ns_ = stamp_ns;
  delta.theta -= bias_ * dt;
  const double c = std::cos(pose_.theta), s = std::sin(pose_.theta);
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = -s * delta.x - c * delta.y;
  F(1, 2) = c * delta.x - s * delta.y;
  F(2, 3) = -dt;
  Eigen::Matrix<double, 4, 3> G = Eigen::Matrix<double, 4, 3>::Zero();  // d(state)/d(delta)
  G << c, -s, 0, s, c, 0, 0, 0, 1, 0, 0, 0;
  const double travelled = std::hypot(delta.x, delta.y);
  const double turned = std::abs(base::WrapAngle(delta.theta));
  const double sd = config_.odometry_sigma_per_m * travelled;
  const double sh =
      config_.heading_sigma_deg_per_m * kDeg * travelled + config_.heading_sigma_per_rad * turned;
  const Eigen::Matrix3d Q = Eigen::Vector3d(sd * sd, sd * sd, sh * sh).asDiagonal();
  const double walk = config_.gyro_bias_walk * kDeg;
  pose_ = base::Compose(pose_, delta);
  pose_.theta = base::WrapAngle(pose_.theta);
  covariance_ = F * covariance_ * F.transpose() + G * Q * G.transpose();
  covariance_(3, 3) += walk * walk * dt;
  distance_ += travelled;
}

void Localizer::Update(const Eigen::MatrixXd& H, const Eigen::MatrixXd& R,
                       const Eigen::VectorXd& innovation, LocalizerUpdate& out) {
  const Eigen::MatrixXd S = H * covariance_ * H.transpose() + R;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
  out.mahalanobis = std::sqrt(std::max(0.0, innovation.dot(ldlt.solve(innovation))));
  if (!(out.mahalanobis <= config_.gate_sigma)) {
    std::ostringstream why;
    why << "gated: " << out.mahalanobis << " sigma from the prediction";
    out.reason = why.str();
    return;
  }
  const Eigen::MatrixXd K =
      covariance_ * H.transpose() * ldlt.solve(Eigen::MatrixXd::Identity(S.rows(), S.cols()));
  const Eigen::Vector4d dx = K * innovation;
  pose_.x += dx(0);
  pose_.y += dx(1);
  pose_.theta = base::WrapAngle(pose_.theta + dx(2));
  bias_ += dx(3);
  const Eigen::Matrix4d I_KH = Eigen::Matrix4d::Identity() - K * H;
  covariance_ = I_KH * covariance_ * I_KH.transpose() + K * R * K.transpose();  // Joseph form
  out.correction = dx.head<3>();
  out.accepted = true;
}

AzimuthMatchConfig Localizer::HeadingWindow() const {
  AzimuthMatchConfig match = config_.azimuth_match;
  match.match_window_deg = std::clamp(3.0 * std::sqrt(covariance_(2, 2)) / kDeg,
                                      match.match_window_deg, config_.max_heading_window_deg);
  return match;
}

WallMatcherConfig Localizer::Search() const {
  WallMatcherConfig matcher = config_.matcher;
  const double sigma = std::sqrt(std::max(covariance_(0, 0), covariance_(1, 1)));
  matcher.search = std::clamp(3.0 * sigma, matcher.search, config_.max_search);
  return matcher;
}

std::vector<LocalizerUpdate> Localizer::Correct(int64_t stamp_ns,
                                                std::span<const msgs::Point> cloud) {
  std::vector<LocalizerUpdate> updates;
  const GaussianMap gaussian = DominantNormals(cloud, config_.azimuth);
  // The sensor's pose in the map.
  const base::Pose2 sensor =
      base::Compose(pose_, {config_.mount_x, config_.mount_y, config_.mount_yaw});
  const Eigen::Vector2d at(sensor.x, sensor.y);

  // Heading (Sec. 3.1): the dominant normals against the walls of the map in range that
  // face the sensor.
  {
    std::vector<std::pair<double, double>> facing;
    for (const digital_map::NearWall& w : walls_.Near(at, config_.azimuth.max_range)) {
      const Eigen::Vector2d mid = 0.5 * (w.segment->a + w.segment->b);
      if ((at - mid).dot(w.segment->normal) > 0.0) facing.emplace_back(w.angle, w.length);
    }
    const std::vector<MapDirection> directions = MapDirections(facing, config_.azimuth);
    const AzimuthCorrection a = MatchAzimuth(gaussian, sensor.theta, directions, HeadingWindow());
    LocalizerUpdate u;
    u.kind = LocalizerUpdate::Kind::kAzimuth;
    u.stamp_ns = stamp_ns;
    u.score = a.pairs;
    if (!a.valid) {
      u.reason = a.reason;
    } else {
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(1, 4);
      H(0, 2) = 1.0;
      Eigen::MatrixXd R(1, 1);
      R(0, 0) = a.variance;
      Eigen::VectorXd innovation(1);
      innovation(0) = a.correction;
      Update(H, R, innovation, u);
    }
    updates.push_back(u);
  }

  // Position (Sec. 3.2, Eq. 1), every match_every metres.
  if (distance_ - distance_at_match_ >= config_.match_every) {
    distance_at_match_ = distance_;
    const base::Pose2 s2 =
        base::Compose(pose_, {config_.mount_x, config_.mount_y, config_.mount_yaw});
    const WallMatch m = MatchWalls(gaussian.walls, {s2.x, s2.y}, s2.theta, model_, Search());
    LocalizerUpdate u;
    u.kind = LocalizerUpdate::Kind::kWalls;
    u.stamp_ns = stamp_ns;
    u.score = m.score;
    if (!m.valid) {
      u.reason = m.reason;
    } else {
      // The sensor's position is the base's plus the mount turned by the heading.
      const double c = std::cos(pose_.theta), s = std::sin(pose_.theta);
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(2, 4);
      H(0, 0) = 1.0;
      H(1, 1) = 1.0;
      H(0, 2) = -s * config_.mount_x - c * config_.mount_y;
      H(1, 2) = c * config_.mount_x - s * config_.mount_y;
      const Eigen::Matrix2d R =
          m.covariance + Eigen::Matrix2d::Identity() * (config_.map_sigma * config_.map_sigma);
      Update(H, R, m.correction, u);
    }
    updates.push_back(u);
  }
  return updates;
}

}  // namespace navgraph::localization
