#include "mapping/eval/trajectory_eval.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "navgraph/base/violation.hpp"

namespace navgraph::mapping {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

// The rotation angle of R in [0, π], robust near 0 and π (acos of the trace is not).
double AngleOf(const Eigen::Matrix3d& r) {
  return Eigen::AngleAxisd(Eigen::Quaterniond(r).normalized()).angle();
}

io::TrajectoryPoint Interpolate(const io::TrajectoryPoint& a, const io::TrajectoryPoint& b,
                                int64_t stamp) {
  const double s =
      static_cast<double>(stamp - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  io::TrajectoryPoint p;
  p.stamp_ns = stamp;
  p.position = a.position + s * (b.position - a.position);
  p.orientation = a.orientation.slerp(s, b.orientation).normalized();
  return p;
}

}  // namespace

const char* AlignmentName(Alignment a) {
  switch (a) {
    case Alignment::kNone:
      return "none";
    case Alignment::kFirst:
      return "first";
    case Alignment::kSe3:
      return "se3";
  }
  return "?";
}

std::optional<Alignment> ParseAlignment(const std::string& name) {
  if (name == "none") return Alignment::kNone;
  if (name == "first") return Alignment::kFirst;
  if (name == "se3") return Alignment::kSe3;
  return std::nullopt;
}

std::string Validate(const TrajectoryEvalConfig& c) {
  std::ostringstream out;
  if (!(c.max_time_difference >= 0.0 && std::isfinite(c.max_time_difference)))
    base::AddViolation(out, "max_time_difference", c.max_time_difference,
                       "0 <= max_time_difference");
  if (!(c.max_interpolation_gap > 0.0 && std::isfinite(c.max_interpolation_gap)))
    base::AddViolation(out, "max_interpolation_gap", c.max_interpolation_gap,
                       "0 < max_interpolation_gap");
  for (size_t i = 0; i < c.rpe_distances.size(); ++i)
    if (!(c.rpe_distances[i] > 0.0 && std::isfinite(c.rpe_distances[i])))
      base::AddViolation(out, ("rpe_distances[" + std::to_string(i) + "]").c_str(),
                         c.rpe_distances[i], "0 < distance");
  if (c.rpe_step < 1) base::AddViolation(out, "rpe_step", c.rpe_step, "1 <= rpe_step");
  if (!(c.lost_threshold > 0.0))
    base::AddViolation(out, "lost_threshold", c.lost_threshold, "0 < lost_threshold");
  for (size_t i = 1; i < c.run_starts_ns.size(); ++i)
    if (c.run_starts_ns[i] <= c.run_starts_ns[i - 1])
      base::AddViolation(out, ("run_starts_ns[" + std::to_string(i) + "]").c_str(),
                         c.run_starts_ns[i], "run_starts_ns increasing");
  return out.str();
}

namespace {

std::optional<io::TrajectoryPoint> Lookup(std::span<const io::TrajectoryPoint> truth, int64_t stamp,
                                          const TrajectoryEvalConfig& config, bool* interpolated) {
  *interpolated = false;
  if (truth.empty()) return std::nullopt;
  // First sample at or after the stamp.
  const auto it =
      std::lower_bound(truth.begin(), truth.end(), stamp,
                       [](const io::TrajectoryPoint& p, int64_t t) { return p.stamp_ns < t; });
  if (it != truth.end() && it->stamp_ns == stamp) return *it;
  const int64_t max_gap = std::llround(config.max_interpolation_gap * 1e9);
  if (config.interpolate && it != truth.begin() && it != truth.end()) {
    const io::TrajectoryPoint& a = *(it - 1);
    const io::TrajectoryPoint& b = *it;
    if (b.stamp_ns - a.stamp_ns <= max_gap) {
      *interpolated = true;
      return Interpolate(a, b, stamp);
    }
  }
  const int64_t max_dt = std::llround(config.max_time_difference * 1e9);
  const io::TrajectoryPoint* best = nullptr;
  if (it != truth.end()) best = &*it;
  if (it != truth.begin() &&
      (best == nullptr || stamp - (it - 1)->stamp_ns <= best->stamp_ns - stamp))
    best = &*(it - 1);
  if (best != nullptr && std::llabs(best->stamp_ns - stamp) <= max_dt) return *best;
  return std::nullopt;
}

}  // namespace

std::optional<io::TrajectoryPoint> TruthAt(std::span<const io::TrajectoryPoint> truth,
                                           int64_t stamp, const TrajectoryEvalConfig& config) {
  bool interpolated = false;
  return Lookup(truth, stamp, config, &interpolated);
}

std::vector<AssociatedPose> Associate(std::span<const io::TrajectoryPoint> estimate,
                                      std::span<const io::TrajectoryPoint> truth,
                                      const TrajectoryEvalConfig& config) {
  std::vector<AssociatedPose> out;
  out.reserve(estimate.size());
  for (size_t i = 0; i < estimate.size(); ++i) {
    bool interpolated = false;
    const auto t = Lookup(truth, estimate[i].stamp_ns, config, &interpolated);
    if (!t) continue;
    AssociatedPose a;
    a.estimate_index = i;
    a.estimate = estimate[i].pose();
    a.truth = t->pose();
    a.stamp_ns = estimate[i].stamp_ns;
    a.interpolated = interpolated;
    out.push_back(a);
  }
  return out;
}

Eigen::Isometry3d UmeyamaAlignment(std::span<const Eigen::Vector3d> src,
                                   std::span<const Eigen::Vector3d> dst, bool* degenerate) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  if (degenerate) *degenerate = true;
  const size_t n = std::min(src.size(), dst.size());
  if (n == 0) return t;
  Eigen::Vector3d mu_s = Eigen::Vector3d::Zero(), mu_d = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    mu_s += src[i];
    mu_d += dst[i];
  }
  mu_s /= static_cast<double>(n);
  mu_d /= static_cast<double>(n);
  // Umeyama (1991) eq. 38-40: Σ = 1/n Σ (d - μd)(s - μs)^T = U D V^T,
  // R = U S V^T with S = diag(1, 1, det(U) det(V)), t = μd - R μs.
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d cov_s = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    sigma += (dst[i] - mu_d) * (src[i] - mu_s).transpose();
    cov_s += (src[i] - mu_s) * (src[i] - mu_s).transpose();
  }
  sigma /= static_cast<double>(n);
  // Rank ≥ 2 of the source spread (not all on one line): the rotation is unique.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov_s / static_cast<double>(n));
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  const bool rank2 = ev(1) > 1e-12 * std::max(1.0, ev(2));
  if (!rank2) {
    t.translation() = mu_d - mu_s;
    return t;
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) s(2, 2) = -1;
  const Eigen::Matrix3d r = svd.matrixU() * s * svd.matrixV().transpose();
  t.linear() = r;
  t.translation() = mu_d - r * mu_s;
  if (degenerate) *degenerate = false;
  return t;
}

double PathLength(std::span<const io::TrajectoryPoint> trajectory) {
  double l = 0.0;
  for (size_t i = 1; i < trajectory.size(); ++i)
    l += (trajectory[i].position - trajectory[i - 1].position).norm();
  return l;
}

TrajectoryEvalResult EvaluateTrajectory(std::span<const io::TrajectoryPoint> estimate,
                                        std::span<const io::TrajectoryPoint> truth,
                                        const TrajectoryEvalConfig& config) {
  TrajectoryEvalResult r;
  r.estimate_poses = estimate.size();
  r.truth_poses = truth.size();
  r.alignment = config.alignment;
  // The run a stamp belongs to (config.run_starts_ns): pairs, segments and path lengths
  // stay within one.
  const auto run_of = [&](int64_t stamp) {
    return size_t(
        std::upper_bound(config.run_starts_ns.begin(), config.run_starts_ns.end(), stamp) -
        config.run_starts_ns.begin());
  };
  for (size_t i = 1; i < truth.size(); ++i)
    if (run_of(truth[i - 1].stamp_ns) == run_of(truth[i].stamp_ns))
      r.truth_path_length += (truth[i].position - truth[i - 1].position).norm();
  if (const std::string e = Validate(config); !e.empty()) {
    r.message = "TrajectoryEvalConfig: " + e;
    return r;
  }
  const std::vector<AssociatedPose> a = Associate(estimate, truth, config);
  r.associated = a.size();
  r.unmatched = estimate.size() - a.size();
  for (const auto& p : a) r.interpolated += p.interpolated ? 1 : 0;
  if (a.size() < 2) {
    r.message = "only " + std::to_string(a.size()) + " of " + std::to_string(estimate.size()) +
                " estimated poses have a true pose within " +
                std::to_string(config.max_time_difference) +
                " s; are the stamps of the same clock (the truth's span is needed)?";
    return r;
  }
  r.duration = static_cast<double>(a.back().stamp_ns - a.front().stamp_ns) * 1e-9;

  // Alignment T (truth ← estimate).
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (config.alignment == Alignment::kFirst) {
    T = a.front().truth * a.front().estimate.inverse();
  } else if (config.alignment == Alignment::kSe3) {
    std::vector<Eigen::Vector3d> src, dst;
    for (const auto& p : a) {
      src.push_back(p.estimate.translation());
      dst.push_back(p.truth.translation());
    }
    T = UmeyamaAlignment(src, dst, &r.alignment_degenerate);
  }
  r.alignment_transform = T;

  // Distance travelled along the truth, for the % figures and the segments.
  std::vector<size_t> run(a.size(), 0);
  for (size_t i = 0; i < a.size(); ++i) run[i] = run_of(a[i].stamp_ns);
  std::vector<double> dist(a.size(), 0.0);
  for (size_t i = 1; i < a.size(); ++i)
    dist[i] = dist[i - 1] + (run[i] == run[i - 1]
                                 ? (a[i].truth.translation() - a[i - 1].truth.translation()).norm()
                                 : 0.0);
  r.matched_path_length = dist.back();

  // ATE (evo APE, translation and rotation parts): E_i = Q_i^-1 T P_i.
  std::vector<double> at, ar;
  at.reserve(a.size());
  ar.reserve(a.size());
  for (const auto& p : a) {
    const Eigen::Isometry3d e = p.truth.inverse() * T * p.estimate;
    at.push_back(e.translation().norm());
    ar.push_back(AngleOf(e.linear()) * kRadToDeg);
  }
  r.ate_errors = at;
  r.lost_threshold = config.lost_threshold;
  double stretch = 0.0;
  for (size_t i = 1; i < a.size(); ++i) {
    if (at[i] <= config.lost_threshold || run[i] != run[i - 1]) {
      stretch = 0.0;
      continue;
    }
    const double dt = static_cast<double>(a[i].stamp_ns - a[i - 1].stamp_ns) * 1e-9;
    r.lost_seconds += dt;
    stretch += dt;
    r.longest_lost_seconds = std::max(r.longest_lost_seconds, stretch);
  }
  r.ate_translation = ComputeStats(std::move(at));
  r.ate_rotation = ComputeStats(std::move(ar));
  r.ate_rmse_percent =
      r.matched_path_length > 0 ? 100.0 * r.ate_translation.rmse / r.matched_path_length : 0.0;

  // RPE per frame (evo rpe, delta 1 frame).
  std::vector<double> rt, rr;
  for (size_t i = 0; i + 1 < a.size(); ++i) {
    if (run[i] != run[i + 1]) continue;
    const Eigen::Isometry3d dq = a[i].truth.inverse() * a[i + 1].truth;
    const Eigen::Isometry3d dp = a[i].estimate.inverse() * a[i + 1].estimate;
    const Eigen::Isometry3d e = dq.inverse() * dp;
    rt.push_back(e.translation().norm());
    rr.push_back(AngleOf(e.linear()) * kRadToDeg);
  }
  r.rpe_translation = ComputeStats(std::move(rt));
  r.rpe_rotation = ComputeStats(std::move(rr));

  // RPE over travelled distances (KITTI devkit's calcSequenceErrors).
  for (double d : config.rpe_distances) {
    SegmentRpe s;
    s.distance = d;
    std::vector<double> errs;
    double sum_t = 0.0, sum_r = 0.0;
    size_t j = 0;
    for (size_t i = 0; i < a.size(); i += static_cast<size_t>(config.rpe_step)) {
      j = std::max(j, i);
      while (j < a.size() && run[j] == run[i] && dist[j] - dist[i] < d) ++j;
      if (j >= a.size()) break;        // no later start reaches d either
      if (run[j] != run[i]) continue;  // the rest of this run is shorter than d
      const Eigen::Isometry3d dq = a[i].truth.inverse() * a[j].truth;
      const Eigen::Isometry3d dp = a[i].estimate.inverse() * a[j].estimate;
      const Eigen::Isometry3d e = dq.inverse() * dp;
      const double et = e.translation().norm();
      errs.push_back(et);
      sum_t += et / d;
      sum_r += AngleOf(e.linear()) * kRadToDeg / d;
    }
    s.segments = errs.size();
    if (s.segments > 0) {
      s.translation_percent = 100.0 * sum_t / static_cast<double>(s.segments);
      s.rotation_deg_per_m = sum_r / static_cast<double>(s.segments);
    }
    s.translation = ComputeStats(std::move(errs));
    r.rpe_segments.push_back(s);
  }
  r.ok = true;
  return r;
}

}  // namespace navgraph::mapping
