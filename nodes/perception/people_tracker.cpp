#include "perception/people_tracker.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "navgraph/base/violation.hpp"

namespace navgraph::perception {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// value > 0 and finite; the negated comparison also rejects NaN.
void CheckPositive(std::ostringstream& out, const char* field, double value,
                   const char* constraint) {
  if (!(value > 0.0) || std::isinf(value)) base::AddViolation(out, field, value, constraint);
}

// 0 <= value <= 1.
void CheckUnit(std::ostringstream& out, const char* field, double value, const char* constraint) {
  if (!(value >= 0.0 && value <= 1.0)) base::AddViolation(out, field, value, constraint);
}

std::string FormatVector(const Eigen::Vector3f& v) {
  std::ostringstream out;
  out << '(';
  for (int i = 0; i < 3; ++i) {
    if (i > 0) out << ", ";
    if (std::isnan(v[i])) {
      out << "nan";
    } else {
      out << v[i];
    }
  }
  out << ')';
  return out.str();
}

// Throws std::invalid_argument naming the first bad observation; checked before any state
// changes so that a rejected update leaves the tracker as it was.
void CheckObservations(std::span<const Observation> observations) {
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const Observation& o = observations[i];
    std::ostringstream error;
    if (!o.centroid.allFinite()) {
      error << "centroid = " << FormatVector(o.centroid) << " is not finite";
    } else if (!o.size.allFinite() || !(o.size.minCoeff() >= 0.f)) {
      error << "size = " << FormatVector(o.size) << " is not finite and >= 0";
    } else if (std::isnan(o.probability)) {
      error << "probability = nan is not in [0, 1]";
    } else if (!(o.probability >= 0.f && o.probability <= 1.f)) {
      error << "probability = " << o.probability << " is not in [0, 1]";
    } else {
      continue;
    }
    throw std::invalid_argument("PeopleTracker::Update: observations[" + std::to_string(i) + "]." +
                                error.str());
  }
}

}  // namespace

std::string Validate(const TrackerConfig& config) {
  std::ostringstream out;
  CheckPositive(out, "gate_mahalanobis", config.gate_mahalanobis,
                "gate_mahalanobis > 0 and finite");
  CheckPositive(out, "gate_distance", config.gate_distance, "gate_distance > 0 and finite");
  if (!(config.gate_min_distance >= 0.0) || std::isinf(config.gate_min_distance)) {
    base::AddViolation(out, "gate_min_distance", config.gate_min_distance,
                       "gate_min_distance >= 0 and finite");
  } else if (config.gate_distance > 0.0 && config.gate_min_distance > config.gate_distance) {
    std::ostringstream both;
    both << config.gate_min_distance << ", gate_distance = " << config.gate_distance;
    base::AddViolation(out, "gate_min_distance", both.str(), "gate_min_distance <= gate_distance");
  }
  CheckPositive(out, "acceleration_sigma", config.acceleration_sigma,
                "acceleration_sigma > 0 and finite");
  CheckPositive(out, "measurement_sigma", config.measurement_sigma,
                "measurement_sigma > 0 and finite");
  CheckPositive(out, "initial_velocity_sigma", config.initial_velocity_sigma,
                "initial_velocity_sigma > 0 and finite");
  CheckPositive(out, "max_speed", config.max_speed, "max_speed > 0 and finite");
  if (!(config.score_weight > 0.0 && config.score_weight <= 1.0)) {
    base::AddViolation(out, "score_weight", config.score_weight, "0 < score_weight <= 1");
  }
  CheckUnit(out, "person_enter_score", config.person_enter_score, "0 <= person_enter_score <= 1");
  CheckUnit(out, "person_exit_score", config.person_exit_score, "0 <= person_exit_score <= 1");
  if (config.person_enter_score >= 0.0 && config.person_exit_score <= 1.0 &&
      config.person_exit_score > config.person_enter_score) {
    std::ostringstream both;
    both << config.person_exit_score << ", person_enter_score = " << config.person_enter_score;
    base::AddViolation(out, "person_exit_score", both.str(),
                       "person_exit_score <= person_enter_score");
  }
  if (!(config.confirm_frames >= 1)) {
    base::AddViolation(out, "confirm_frames", config.confirm_frames, "confirm_frames >= 1");
  }
  if (!(config.tentative_coast_time >= 0.0) || std::isinf(config.tentative_coast_time)) {
    base::AddViolation(out, "tentative_coast_time", config.tentative_coast_time,
                       "tentative_coast_time >= 0 and finite");
  }
  if (!(config.max_coast_time >= 0.0) || std::isinf(config.max_coast_time)) {
    base::AddViolation(out, "max_coast_time", config.max_coast_time,
                       "max_coast_time >= 0 and finite");
  }
  if (config.max_coast_time >= 0.0 && std::isfinite(config.tentative_coast_time) &&
      config.tentative_coast_time > config.max_coast_time) {
    std::ostringstream both;
    both << config.tentative_coast_time << ", max_coast_time = " << config.max_coast_time;
    base::AddViolation(out, "tentative_coast_time", both.str(),
                       "tentative_coast_time <= max_coast_time");
  }
  if (!(config.shape_weight > 0.0 && config.shape_weight <= 1.0)) {
    base::AddViolation(out, "shape_weight", config.shape_weight, "0 < shape_weight <= 1");
  }
  return out.str();
}

PeopleTracker::PeopleTracker(const TrackerConfig& config) : config_(config) {
  if (const std::string error = Validate(config_); !error.empty()) {
    throw std::invalid_argument("TrackerConfig: " + error);
  }
}

void PeopleTracker::Reset() {
  tracks_.clear();
  has_stamp_ = false;
  last_stamp_ns_ = 0;
  next_id_ = 1;
}

// Constant-velocity prediction with the discrete white noise acceleration model
// (Bar-Shalom et al. 2001, Sec. 6.3): an acceleration of variance σa², constant over the
// interval, moves the position by a dt²/2 and the velocity by a dt, so Q = σa² Γ Γᵀ with
// Γ = (dt²/2, dt) per axis.
void PeopleTracker::Predict(Track& track, double dt) const {
  if (dt <= 0.0) return;
  track.position += dt * track.velocity;
  Eigen::Matrix4d f = Eigen::Matrix4d::Identity();
  f.topRightCorner<2, 2>().diagonal().setConstant(dt);
  const double q = config_.acceleration_sigma * config_.acceleration_sigma;
  const double dt2 = dt * dt;
  Eigen::Matrix4d noise = Eigen::Matrix4d::Zero();
  noise.topLeftCorner<2, 2>().diagonal().setConstant(q * dt2 * dt2 / 4.0);
  noise.topRightCorner<2, 2>().diagonal().setConstant(q * dt2 * dt / 2.0);
  noise.bottomLeftCorner<2, 2>().diagonal().setConstant(q * dt2 * dt / 2.0);
  noise.bottomRightCorner<2, 2>().diagonal().setConstant(q * dt2);
  track.covariance = f * track.covariance * f.transpose() + noise;
}

// Kalman update with the world x–y of the observation's centroid (H = [I 0]); the Joseph
// form keeps the covariance symmetric positive definite.
void PeopleTracker::Correct(Track& track, const Eigen::Vector3d& world,
                            const Observation& observation, int32_t index, int64_t stamp_ns) const {
  const double r = config_.measurement_sigma * config_.measurement_sigma;
  const Eigen::Matrix4d& p = track.covariance;
  const Eigen::Matrix2d s = p.topLeftCorner<2, 2>() + r * Eigen::Matrix2d::Identity();
  const Eigen::Matrix<double, 4, 2> gain = p.leftCols<2>() * s.inverse();
  const Eigen::Vector2d innovation = world.head<2>() - track.position;
  Eigen::Vector4d state;
  state << track.position, track.velocity;
  state += gain * innovation;
  Eigen::Matrix4d a = Eigen::Matrix4d::Identity();
  a.leftCols<2>() -= gain;  // I − K H
  track.covariance = a * p * a.transpose() + r * gain * gain.transpose();
  track.position = state.head<2>();
  track.velocity = state.tail<2>();
  const double speed = track.velocity.norm();
  if (speed > config_.max_speed) track.velocity *= config_.max_speed / speed;

  // A non-candidate (associate_non_candidates) moves the track but says nothing of its
  // shape or class: its cluster failed the size gates of a person.
  if (observation.candidate) {
    const auto w = static_cast<float>(config_.shape_weight);
    track.size = (1.f - w) * track.size + w * observation.size;
    track.z = (1.0 - config_.shape_weight) * track.z + config_.shape_weight * world.z();
    UpdateScore(track, observation.probability);
  }
  ++track.hits;
  track.misses = 0;
  track.last_seen_ns = stamp_ns;
  track.observation = index;
}

// Paper Sec. 4.1, "weighted by previous recognition results": s_k = (1 − w_k) s_{k−1} +
// w_k p_k with w_k = max(1/k, w). The first frames average all results equally (so the
// first one does not decide alone); later ones forget old results exponentially.
void PeopleTracker::UpdateScore(Track& track, float probability) const {
  ++track.scored;
  const double w = std::max(1.0 / track.scored, config_.score_weight);
  track.person_score =
      static_cast<float>((1.0 - w) * track.person_score + w * static_cast<double>(probability));
}

Track PeopleTracker::Birth(const Eigen::Vector3d& world, const Observation& observation,
                           int32_t index, int64_t stamp_ns) {
  Track track;
  track.id = next_id_++;
  track.position = world.head<2>();
  track.velocity.setZero();
  const double r = config_.measurement_sigma * config_.measurement_sigma;
  const double v = config_.initial_velocity_sigma * config_.initial_velocity_sigma;
  track.covariance = Eigen::Vector4d(r, r, v, v).asDiagonal();
  track.z = world.z();
  track.size = observation.size;
  UpdateScore(track, observation.probability);
  track.hits = 1;
  track.misses = 0;
  track.first_seen_ns = stamp_ns;
  track.last_seen_ns = stamp_ns;
  track.observation = index;
  return track;
}

std::span<const Track> PeopleTracker::Update(int64_t stamp_ns,
                                             const Eigen::Isometry3d& sensor_to_world,
                                             std::span<const Observation> observations) {
  if (has_stamp_ && stamp_ns < last_stamp_ns_) {
    throw std::invalid_argument("PeopleTracker::Update: stamp " + std::to_string(stamp_ns) +
                                " ns is before the previous stamp " +
                                std::to_string(last_stamp_ns_) + " ns");
  }
  if (!sensor_to_world.matrix().allFinite()) {
    throw std::invalid_argument("PeopleTracker::Update: sensor_to_world is not finite");
  }
  if (observations.size() > static_cast<std::size_t>(std::numeric_limits<int32_t>::max())) {
    throw std::length_error("PeopleTracker::Update: more than 2^31 - 1 observations");
  }
  CheckObservations(observations);

  // A gap longer than any coast time: every track would be dropped below anyway.
  const double dt = has_stamp_ ? 1e-9 * static_cast<double>(stamp_ns - last_stamp_ns_) : 0.0;
  if (dt > config_.max_coast_time) tracks_.clear();
  has_stamp_ = true;
  last_stamp_ns_ = stamp_ns;

  for (Track& track : tracks_) {
    Predict(track, dt);
    track.observation = -1;
  }

  world_.resize(observations.size());
  eligible_.clear();
  for (std::size_t j = 0; j < observations.size(); ++j) {
    world_[j] = sensor_to_world * observations[j].centroid.cast<double>();
    if (observations[j].candidate || config_.associate_non_candidates) {
      eligible_.push_back(static_cast<int>(j));
    }
  }

  // Association cost: the negative log-likelihood of the innovation, d² + ln det S (up to
  // a constant), so that a wide, long-coasting track does not win observations over a
  // tight one at the same Mahalanobis distance. Gated pairs are forbidden.
  const double r = config_.measurement_sigma * config_.measurement_sigma;
  const double gate_d2 = config_.gate_mahalanobis * config_.gate_mahalanobis;
  const double gate_e2 = config_.gate_distance * config_.gate_distance;
  const double gate_min_e2 = config_.gate_min_distance * config_.gate_min_distance;
  cost_.resize(static_cast<Eigen::Index>(tracks_.size()),
               static_cast<Eigen::Index>(eligible_.size()));
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const Track& track = tracks_[i];
    const Eigen::Matrix2d s =
        track.covariance.topLeftCorner<2, 2>() + r * Eigen::Matrix2d::Identity();
    const Eigen::Matrix2d s_inv = s.inverse();
    const double log_det = std::log(s.determinant());
    for (std::size_t k = 0; k < eligible_.size(); ++k) {
      const Eigen::Vector2d innovation =
          world_[static_cast<std::size_t>(eligible_[k])].head<2>() - track.position;
      const double d2 = innovation.dot(s_inv * innovation);
      const double e2 = innovation.squaredNorm();
      const bool inside = e2 <= gate_e2 && (d2 <= gate_d2 || e2 <= gate_min_e2);
      cost_(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) =
          inside ? d2 + log_det : kInf;
    }
  }
  assignment_ = SolveAssignment(cost_);

  std::vector<char>& used = used_;
  used.assign(observations.size(), 0);
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const int k = assignment_[i];
    if (k < 0) continue;
    const auto j = static_cast<std::size_t>(eligible_[static_cast<std::size_t>(k)]);
    Correct(tracks_[i], world_[j], observations[j], static_cast<int32_t>(j), stamp_ns);
    used[j] = 1;
  }

  // Drop the tracks unseen for too long: tentative ones quickly, confirmed ones after
  // coasting through an occlusion.
  std::erase_if(tracks_, [&](Track& track) {
    if (track.observation >= 0) return false;
    ++track.misses;
    const double unseen = 1e-9 * static_cast<double>(stamp_ns - track.last_seen_ns);
    const double limit =
        track.hits < config_.confirm_frames ? config_.tentative_coast_time : config_.max_coast_time;
    return unseen > limit;
  });

  // New tracks only from candidates no track took; appended, so tracks_ stays id-ordered.
  for (std::size_t j = 0; j < observations.size(); ++j) {
    if (!used[j] && observations[j].candidate) {
      tracks_.push_back(Birth(world_[j], observations[j], static_cast<int32_t>(j), stamp_ns));
    }
  }

  // The is_person state with hysteresis (docs/perception-tracking.md), and each track's
  // centroid seen from the current sensor pose.
  const Eigen::Isometry3d world_to_sensor = sensor_to_world.inverse();
  for (Track& track : tracks_) {
    if (!track.is_person) {
      track.is_person = track.scored >= config_.confirm_frames &&
                        track.person_score >= config_.person_enter_score;
    } else {
      track.is_person = track.person_score >= config_.person_exit_score;
    }
    const Eigen::Vector3d world(track.position.x(), track.position.y(), track.z);
    track.centroid_sensor = (world_to_sensor * world).cast<float>();
  }
  return tracks_;
}

// Shortest augmenting path form of the Hungarian method (Kuhn 1955; Jonker and Volgenant
// 1987) with row and column potentials: each row in turn is added by a Dijkstra-like search
// over reduced costs, so the whole is O(n² m) for n <= m.
std::vector<int> SolveAssignment(const Eigen::MatrixXd& cost) {
  const auto rows = static_cast<int>(cost.rows());
  const auto cols = static_cast<int>(cost.cols());
  std::vector<int> row_to_column(static_cast<std::size_t>(rows), -1);
  if (rows == 0 || cols == 0) return row_to_column;

  // Forbidden pairs get a finite cost larger than any complete assignment of allowed ones,
  // so the solution first maximises the number of allowed pairs, then minimises their cost.
  double lo = kInf;
  double hi = -kInf;
  for (Eigen::Index r = 0; r < cost.rows(); ++r) {
    for (Eigen::Index c = 0; c < cost.cols(); ++c) {
      const double v = cost(r, c);
      if (std::isnan(v) || v == -kInf) {
        throw std::invalid_argument("SolveAssignment: cost(" + std::to_string(r) + ", " +
                                    std::to_string(c) + ") is NaN or -infinity");
      }
      if (v != kInf) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  if (lo == kInf) return row_to_column;  // every pair is forbidden
  const bool transpose = rows > cols;
  const int n = transpose ? cols : rows;
  const int m = transpose ? rows : cols;
  const double forbidden = (hi - lo) * n + 1.0;
  if (!std::isfinite(forbidden)) {
    throw std::invalid_argument("SolveAssignment: the finite costs span too wide a range");
  }
  auto a = [&](int i, int j) {  // 1-based, rows of the n side
    const double v = transpose ? cost(j - 1, i - 1) : cost(i - 1, j - 1);
    return v == kInf ? forbidden : v - lo;
  };

  // u, v: potentials; p[j]: the row matched to column j (0 = none); way[j]: the previous
  // column on the shortest path to j. Index 0 is the virtual column of the row being added.
  std::vector<double> u(static_cast<std::size_t>(n) + 1, 0.0);
  std::vector<double> v(static_cast<std::size_t>(m) + 1, 0.0);
  std::vector<int> p(static_cast<std::size_t>(m) + 1, 0);
  std::vector<int> way(static_cast<std::size_t>(m) + 1, 0);
  std::vector<double> min_reduced(static_cast<std::size_t>(m) + 1);
  std::vector<char> visited(static_cast<std::size_t>(m) + 1);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(min_reduced.begin(), min_reduced.end(), kInf);
    std::fill(visited.begin(), visited.end(), 0);
    do {
      visited[static_cast<std::size_t>(j0)] = 1;
      const int i0 = p[static_cast<std::size_t>(j0)];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        const auto sj = static_cast<std::size_t>(j);
        if (visited[sj]) continue;
        const double reduced = a(i0, j) - u[static_cast<std::size_t>(i0)] - v[sj];
        if (reduced < min_reduced[sj]) {
          min_reduced[sj] = reduced;
          way[sj] = j0;
        }
        if (min_reduced[sj] < delta) {
          delta = min_reduced[sj];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        const auto sj = static_cast<std::size_t>(j);
        if (visited[sj]) {
          u[static_cast<std::size_t>(p[sj])] += delta;
          v[sj] -= delta;
        } else {
          min_reduced[sj] -= delta;
        }
      }
      j0 = j1;
    } while (p[static_cast<std::size_t>(j0)] != 0);
    // Flip the augmenting path back to the virtual column.
    do {
      const int j1 = way[static_cast<std::size_t>(j0)];
      p[static_cast<std::size_t>(j0)] = p[static_cast<std::size_t>(j1)];
      j0 = j1;
    } while (j0 != 0);
  }

  for (int j = 1; j <= m; ++j) {
    const int i = p[static_cast<std::size_t>(j)];
    if (i == 0) continue;
    const int row = transpose ? j - 1 : i - 1;
    const int col = transpose ? i - 1 : j - 1;
    if (cost(row, col) != kInf) row_to_column[static_cast<std::size_t>(row)] = col;
  }
  return row_to_column;
}

}  // namespace navgraph::perception
