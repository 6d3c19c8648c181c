#include "sim/robot/robot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/angle.hpp"
#include "navgraph/base/violation.hpp"

namespace navgraph::sim {
namespace {

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

std::string Validate(const RobotLimits& l) {
  if (!(l.max_speed > 0) || !Finite(l.max_speed)) {
    return base::Violation("max_speed", l.max_speed, "0 < max_speed < inf");
  }
  if (!(l.max_acceleration > 0) || !Finite(l.max_acceleration)) {
    return base::Violation("max_acceleration", l.max_acceleration, "0 < max_acceleration < inf");
  }
  if (!(l.max_deceleration > 0) || !Finite(l.max_deceleration)) {
    return base::Violation("max_deceleration", l.max_deceleration, "0 < max_deceleration < inf");
  }
  if (!(l.max_curvature > 0) || !Finite(l.max_curvature)) {
    return base::Violation("max_curvature", l.max_curvature, "0 < max_curvature < inf");
  }
  if (!(l.max_curvature_rate > 0) || !Finite(l.max_curvature_rate)) {
    return base::Violation("max_curvature_rate", l.max_curvature_rate,
                           "0 < max_curvature_rate < inf");
  }
  return "";
}

std::string Validate(const FollowerConfig& c) {
  if (!(c.cruise_speed > 0) || !Finite(c.cruise_speed)) {
    return base::Violation("cruise_speed", c.cruise_speed, "0 < cruise_speed < inf");
  }
  if (!(c.lookahead > 0) || !Finite(c.lookahead)) {
    return base::Violation("lookahead", c.lookahead, "0 < lookahead < inf");
  }
  if (!(c.max_lateral_accel > 0) || !Finite(c.max_lateral_accel)) {
    return base::Violation("max_lateral_accel", c.max_lateral_accel, "0 < max_lateral_accel < inf");
  }
  if (!(c.goal_tolerance > 0) || !Finite(c.goal_tolerance)) {
    return base::Violation("goal_tolerance", c.goal_tolerance, "0 < goal_tolerance < inf");
  }
  if (!(c.deceleration_share > 0 && c.deceleration_share <= 1)) {
    return base::Violation("deceleration_share", c.deceleration_share,
                           "0 < deceleration_share <= 1");
  }
  if (!(c.profile_resolution > 0) || !Finite(c.profile_resolution)) {
    return base::Violation("profile_resolution", c.profile_resolution,
                           "0 < profile_resolution < inf");
  }
  return "";
}

// ---------------------------------------------------------------------------------------
// KinematicRobot

KinematicRobot::KinematicRobot(const RobotLimits& limits, const RobotState& initial)
    : limits_(limits), state_(initial) {
  if (const std::string error = Validate(limits); !error.empty()) {
    throw std::invalid_argument("RobotLimits: " + error);
  }
  state_.theta = base::WrapAngle(state_.theta);
}

void KinematicRobot::Step(double dt, const Command& command) {
  if (!(dt > 0) || !Finite(dt) || !Finite(command.speed) || !Finite(command.curvature)) {
    std::ostringstream out;
    out << "KinematicRobot::Step: dt = " << dt << ", command (" << command.speed << " m/s, "
        << command.curvature << " 1/m): dt must be > 0 and all finite";
    throw std::invalid_argument(out.str());
  }
  // Sec. 3 (trajectory generation): the speed within [0, max_speed], reached at no more
  // than the acceleration / deceleration limits.
  const double v0 = state_.speed;
  const double v_target = std::clamp(command.speed, 0.0, limits_.max_speed);
  const double v1 =
      std::clamp(v_target, v0 - limits_.max_deceleration * dt, v0 + limits_.max_acceleration * dt);
  // The curvature within ±max_curvature, reached at no more than max_curvature_rate.
  const double k_target =
      std::clamp(command.curvature, -limits_.max_curvature, limits_.max_curvature);
  const double k = std::clamp(k_target, state_.curvature - limits_.max_curvature_rate * dt,
                              state_.curvature + limits_.max_curvature_rate * dt);

  // The exact arc: κ held, v linear over the step, so the path is a circle of length s.
  const double s = 0.5 * (v0 + v1) * dt;
  const double turn = k * s;
  const double th0 = state_.theta;
  if (std::abs(turn) < 1e-9) {
    // Second-order expansion of the arc about κ = 0 (error O(s κ²·s²)).
    const double mid = th0 + 0.5 * turn;
    state_.x += s * std::cos(mid);
    state_.y += s * std::sin(mid);
  } else {
    const double th1 = th0 + turn;
    state_.x += (std::sin(th1) - std::sin(th0)) / k;
    state_.y -= (std::cos(th1) - std::cos(th0)) / k;
  }
  state_.theta = base::WrapAngle(th0 + turn);
  state_.curvature = k;
  state_.speed = v1;
  state_.distance += s;
  state_.t += dt;
}

// ---------------------------------------------------------------------------------------
// RouteFollower

RouteFollower::RouteFollower(std::vector<Eigen::Vector2d> route, const FollowerConfig& config,
                             const RobotLimits& limits)
    : config_(config), limits_(limits) {
  if (const std::string error = Validate(config); !error.empty()) {
    throw std::invalid_argument("FollowerConfig: " + error);
  }
  if (const std::string error = Validate(limits); !error.empty()) {
    throw std::invalid_argument("RobotLimits: " + error);
  }
  for (const Eigen::Vector2d& p : route) {
    if (!p.allFinite()) throw std::invalid_argument("RouteFollower: a route point is not finite");
    if (route_.empty() || (p - route_.back()).norm() > 1e-6) route_.push_back(p);
  }
  cumulative_.assign(route_.size(), 0.0);
  for (size_t i = 1; i < route_.size(); ++i) {
    cumulative_[i] = cumulative_[i - 1] + (route_[i] - route_[i - 1]).norm();
  }
  if (route_.empty()) {
    finished_ = true;
    return;
  }

  // The speed profile: the curve limit of the route's curvature, estimated over a window
  // of one lookahead, then limited backwards by braking to 0 at the end.
  const double total = length();
  const double ds = config_.profile_resolution;
  const auto n = static_cast<size_t>(std::ceil(total / ds)) + 1;
  const double cruise = std::min(config_.cruise_speed, limits_.max_speed);
  // Turn angle at each interior vertex, at its arc length.
  std::vector<std::pair<double, double>> turns;
  for (size_t i = 1; i + 1 < route_.size(); ++i) {
    const Eigen::Vector2d a = route_[i] - route_[i - 1];
    const Eigen::Vector2d b = route_[i + 1] - route_[i];
    const double angle = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    turns.emplace_back(cumulative_[i], std::abs(angle));
  }
  const double window = config_.lookahead;
  profile_.assign(n, cruise);
  size_t lo = 0;
  size_t hi = 0;
  double in_window = 0.0;  // sum of |turn| with arc in (s - window/2, s + window/2]
  for (size_t j = 0; j < n; ++j) {
    const double s = std::min(static_cast<double>(j) * ds, total);
    while (hi < turns.size() && turns[hi].first <= s + 0.5 * window)
      in_window += turns[hi++].second;
    while (lo < hi && turns[lo].first <= s - 0.5 * window) in_window -= turns[lo++].second;
    const double kappa = std::max(in_window, 0.0) / window;
    if (kappa > 1e-12) profile_[j] = std::min(cruise, std::sqrt(config_.max_lateral_accel / kappa));
  }
  const double a_plan = config_.deceleration_share * limits_.max_deceleration;
  profile_.back() = 0.0;
  for (size_t j = n - 1; j-- > 0;) {
    const double s_next = std::min(static_cast<double>(j + 1) * ds, total);
    const double step = s_next - static_cast<double>(j) * ds;
    profile_[j] = std::min(profile_[j], std::sqrt(profile_[j + 1] * profile_[j + 1] +
                                                  2.0 * a_plan * std::max(step, 0.0)));
  }
}

double RouteFollower::length() const { return cumulative_.empty() ? 0.0 : cumulative_.back(); }

Eigen::Vector2d RouteFollower::PointAt(double s) const {
  if (route_.size() == 1 || s <= 0) return route_.front();
  if (s >= length()) return route_.back();
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
  const size_t i = static_cast<size_t>(it - cumulative_.begin()) - 1;
  const double len = cumulative_[i + 1] - cumulative_[i];
  const double t = len > 0 ? (s - cumulative_[i]) / len : 0.0;
  return route_[i] + t * (route_[i + 1] - route_[i]);
}

double RouteFollower::ProfileAt(double s) const {
  if (profile_.size() < 2) return 0.0;
  const double ds = config_.profile_resolution;
  const double f = std::clamp(s / ds, 0.0, static_cast<double>(profile_.size() - 1));
  const auto j = std::min(static_cast<size_t>(f), profile_.size() - 2);
  const double t = std::min(f - static_cast<double>(j), 1.0);
  return profile_[j] + t * (profile_[j + 1] - profile_[j]);
}

double RouteFollower::DistanceToRoute(const Eigen::Vector2d& p) const {
  if (route_.empty()) return std::numeric_limits<double>::infinity();
  double best = (p - route_.front()).norm();
  for (size_t i = 0; i + 1 < route_.size(); ++i) {
    const Eigen::Vector2d ab = route_[i + 1] - route_[i];
    const double t = std::clamp((p - route_[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (route_[i] + t * ab - p).norm());
  }
  return best;
}

Command RouteFollower::Next(const RobotState& state) {
  if (route_.empty()) {
    finished_ = true;
    return {0.0, state.curvature};
  }
  const Eigen::Vector2d p(state.x, state.y);

  // Progress: the projection onto the route, only ahead of the last one and no further
  // than the distance driven since plus the lookahead.
  const double travel = started_ ? std::max(state.distance - last_distance_, 0.0) : 0.0;
  started_ = true;
  last_distance_ = state.distance;
  const double s_lo = progress_;
  const double s_hi = progress_ + travel + config_.lookahead;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = segment_; i + 1 < route_.size() && cumulative_[i] <= s_hi; ++i) {
    const Eigen::Vector2d ab = route_[i + 1] - route_[i];
    const double len = cumulative_[i + 1] - cumulative_[i];
    const double t_lo = std::max(0.0, (s_lo - cumulative_[i]) / len);
    const double t_hi = std::min(1.0, (s_hi - cumulative_[i]) / len);
    if (t_lo > t_hi) continue;
    const double t = std::clamp((p - route_[i]).dot(ab) / ab.squaredNorm(), t_lo, t_hi);
    const double d = (route_[i] + t * ab - p).norm();
    if (d < best - 1e-9) {
      best = d;
      segment_ = i;
      progress_ = cumulative_[i] + t * len;
    }
  }

  // Pure pursuit towards the carrot `lookahead` ahead along the route.
  const double total = length();
  const Eigen::Vector2d carrot = PointAt(progress_ + config_.lookahead);
  const double c = std::cos(state.theta);
  const double sn = std::sin(state.theta);
  const Eigen::Vector2d rel = carrot - p;
  const double lx = c * rel.x() + sn * rel.y();
  const double ly = -sn * rel.x() + c * rel.y();
  const double d2 = rel.squaredNorm();
  double kappa = state.curvature;
  if (lx < 0) {
    kappa = ly >= 0 ? limits_.max_curvature : -limits_.max_curvature;
  } else if (d2 > 1e-12) {
    kappa = std::clamp(2.0 * ly / d2, -limits_.max_curvature, limits_.max_curvature);
  }

  // The end: stop within goal_tolerance, or once past the end point.
  const Eigen::Vector2d goal = route_.back();
  const double d_goal = (goal - p).norm();
  const double remaining = total - progress_;
  const Eigen::Vector2d end_dir =
      route_.size() >= 2 ? Eigen::Vector2d((route_.back() - route_[route_.size() - 2]).normalized())
                         : Eigen::Vector2d::UnitX();
  // (A one-point route has no direction to pass it in: only the tolerance ends it.)
  const bool passed =
      route_.size() >= 2 && (goal - p).dot(end_dir) <= 0 && remaining <= config_.lookahead;
  if ((d_goal <= config_.goal_tolerance && remaining <= config_.goal_tolerance) || passed) {
    stopping_ = true;
  }
  if (stopping_) {
    if (state.speed <= 1e-9) finished_ = true;
    return {0.0, kappa};
  }

  const double a_plan = config_.deceleration_share * limits_.max_deceleration;
  double v = std::min(config_.cruise_speed, limits_.max_speed);
  v = std::min(v, route_.size() >= 2 ? ProfileAt(progress_) : v);
  if (remaining <= config_.lookahead) v = std::min(v, std::sqrt(2.0 * a_plan * d_goal));
  if (std::abs(kappa) > 1e-12)
    v = std::min(v, std::sqrt(config_.max_lateral_accel / std::abs(kappa)));
  return {v, kappa};
}

}  // namespace navgraph::sim
