#include "mapping/map_render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "navgraph/base/violation.hpp"

namespace navgraph::mapping {
namespace {

cv::Scalar Bgr(const RenderConfig::Rgb& c) { return cv::Scalar(c[2], c[1], c[0]); }

// 1, 2 or 5 × 10^k metres, about a fifth of the picture's width.
double NiceLength(double width_m) {
  const double target = width_m / 5.0;
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= target) return m * p;
  return p;
}

double QuantileOf(std::vector<float> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k =
      std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

std::string Validate(const RenderConfig& c) {
  std::ostringstream out;
  if (!(c.resolution >= 0.f && std::isfinite(c.resolution)))
    base::AddViolation(out, "resolution", c.resolution, "0 <= resolution");
  if (c.max_size < 64 || c.max_size > 16384)
    base::AddViolation(out, "max_size", c.max_size, "64 <= max_size <= 16384");
  if (!(c.margin >= 0.f && std::isfinite(c.margin)))
    base::AddViolation(out, "margin", c.margin, "0 <= margin");
  if (!(c.low_quantile >= 0.f && c.low_quantile < c.high_quantile && c.high_quantile <= 1.f))
    base::AddViolation(out, "low_quantile", c.low_quantile,
                       "0 <= low_quantile < high_quantile <= 1");
  if (c.trajectory_thickness < 1 || c.trajectory_thickness > 20)
    base::AddViolation(out, "trajectory_thickness", c.trajectory_thickness,
                       "1 <= trajectory_thickness <= 20");
  if (!(c.max_time_gap > 0))
    base::AddViolation(out, "max_time_gap", c.max_time_gap, "max_time_gap > 0");
  if (c.flagged_radius < 0 || c.flagged_radius > 20)
    base::AddViolation(out, "flagged_radius", c.flagged_radius, "0 <= flagged_radius <= 20");
  return out.str();
}

void RenderMapTopDown(const std::filesystem::path& png, std::span<const Eigen::Vector3f> points,
                      std::span<const io::TrajectoryPoint> estimate,
                      std::span<const io::TrajectoryPoint> truth, const RenderConfig& config,
                      const RenderLayers& layers) {
  if (const std::string e = Validate(config); !e.empty())
    throw std::invalid_argument("RenderConfig: " + e);
  const bool by_intensity = config.color_by == RenderConfig::ColorBy::kIntensity;
  if (by_intensity && layers.intensity.size() != points.size())
    throw std::invalid_argument("RenderMapTopDown: " + std::to_string(layers.intensity.size()) +
                                " intensities for " + std::to_string(points.size()) + " points");
  for (uint32_t i : layers.flagged)
    if (i >= points.size())
      throw std::invalid_argument("RenderMapTopDown: flagged index " + std::to_string(i) +
                                  " past the " + std::to_string(points.size()) + " points");

  // Bounds of everything drawn.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  const auto grow = [&](double x, double y) {
    lo = lo.cwiseMin(Eigen::Vector2d(x, y));
    hi = hi.cwiseMax(Eigen::Vector2d(x, y));
  };
  for (const auto& p : points)
    if (p.allFinite()) grow(p.x(), p.y());
  for (auto traj : {estimate, truth})
    for (const auto& t : traj)
      if (t.position.allFinite()) grow(t.position.x(), t.position.y());
  if (!(lo.x() <= hi.x()))
    throw std::invalid_argument("RenderMapTopDown: " + png.string() +
                                ": nothing to draw (no finite point or pose)");
  lo.array() -= config.margin;
  hi.array() += config.margin;
  const double extent = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1.0});
  double res = config.resolution > 0 ? config.resolution : extent / config.max_size;
  res = std::max(res, extent / config.max_size);  // cap the picture at max_size
  const int width = std::max(64, static_cast<int>(std::ceil((hi.x() - lo.x()) / res)));
  const int height = std::max(64, static_cast<int>(std::ceil((hi.y() - lo.y()) / res)));
  const auto pixel = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::floor((x - lo.x()) / res)),
                     height - 1 - static_cast<int>(std::floor((y - lo.y()) / res)));
  };

  // Per pixel the highest point (what one sees from above) and the value it shows.
  std::vector<float> top(static_cast<size_t>(width) * height,
                         -std::numeric_limits<float>::infinity());
  std::vector<float> value(top.size(), 0.f);
  std::vector<float> values;
  values.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (!p.allFinite()) continue;
    const cv::Point q = pixel(p.x(), p.y());
    if (q.x < 0 || q.y < 0 || q.x >= width || q.y >= height) continue;
    const size_t k = static_cast<size_t>(q.y) * width + q.x;
    const float v = by_intensity ? layers.intensity[i] : p.z();
    values.push_back(v);
    if (p.z() > top[k]) {
      top[k] = p.z();
      value[k] = v;
    }
  }
  const double vlo = QuantileOf(values, config.low_quantile);
  double vhi = QuantileOf(values, config.high_quantile);
  if (!(vhi > vlo)) vhi = vlo + 1.0;

  cv::Mat gray(height, width, CV_8UC1, cv::Scalar(0));
  cv::Mat mask(height, width, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const size_t k = static_cast<size_t>(y) * width + x;
      if (!std::isfinite(top[k])) continue;
      const double s = std::clamp((value[k] - vlo) / (vhi - vlo), 0.0, 1.0);
      gray.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(s * 255.0));
      mask.at<uint8_t>(y, x) = 255;
    }
  cv::Mat colored;
  cv::applyColorMap(gray, colored, cv::COLORMAP_TURBO);
  cv::Mat image(height, width, CV_8UC3, Bgr(config.background));
  colored.copyTo(image, mask);

  for (uint32_t i : layers.flagged) {
    const auto& p = points[i];
    if (!p.allFinite()) continue;
    cv::circle(image, pixel(p.x(), p.y()), config.flagged_radius, Bgr(config.flagged_color),
               cv::FILLED);
  }
  const auto polyline = [&](std::span<const io::TrajectoryPoint> t, const RenderConfig::Rgb& c) {
    std::vector<cv::Point> pts;
    const auto draw = [&] {
      if (pts.size() == 1)
        cv::circle(image, pts[0], config.trajectory_thickness, Bgr(c), cv::FILLED);
      if (pts.size() >= 2)
        cv::polylines(image, pts, false, Bgr(c), config.trajectory_thickness, cv::LINE_AA);
      pts.clear();
    };
    const auto max_gap = static_cast<int64_t>(config.max_time_gap * 1e9);
    int64_t last_stamp = 0;
    for (const auto& p : t)
      if (p.position.allFinite()) {
        if (!pts.empty() && p.stamp_ns - last_stamp > max_gap) draw();
        last_stamp = p.stamp_ns;
        const cv::Point q = pixel(p.position.x(), p.position.y());
        if (pts.empty() || pts.back() != q) pts.push_back(q);
      }
    draw();
  };
  polyline(truth, config.truth_color);
  polyline(estimate, config.estimate_color);

  // Scale bar bottom left, legend top right, title top left.
  const cv::Scalar ink(0, 0, 0);
  const double bar_m = NiceLength((hi.x() - lo.x()));
  const int bar_px = static_cast<int>(std::lround(bar_m / res));
  const cv::Point b0(15, height - 20), b1(15 + bar_px, height - 20);
  cv::line(image, b0, b1, ink, 3);
  cv::line(image, b0 + cv::Point(0, -6), b0 + cv::Point(0, 6), ink, 2);
  cv::line(image, b1 + cv::Point(0, -6), b1 + cv::Point(0, 6), ink, 2);
  std::ostringstream bar;
  bar << bar_m << " m";
  cv::putText(image, bar.str(), b0 + cv::Point(0, -10), cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1,
              cv::LINE_AA);
  int ly = 20;
  const auto legend = [&](const std::string& text, const cv::Scalar& c) {
    const cv::Point at(std::max(5, width - 220), ly);
    cv::line(image, at + cv::Point(0, -4), at + cv::Point(20, -4), c, 3);
    cv::putText(image, text, at + cv::Point(26, 0), cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1,
                cv::LINE_AA);
    ly += 18;
  };
  if (!truth.empty()) legend("true trajectory", Bgr(config.truth_color));
  if (!estimate.empty()) legend("estimated trajectory", Bgr(config.estimate_color));
  if (!layers.flagged.empty()) legend("flagged points", Bgr(config.flagged_color));
  std::ostringstream scale;
  scale.precision(3);
  scale << (by_intensity ? "intensity " : "height ") << vlo << " .. " << vhi
        << (by_intensity ? "" : " m");
  legend(scale.str(), cv::Scalar(0, 0, 0));
  if (!config.title.empty())
    cv::putText(image, config.title, cv::Point(10, 22), cv::FONT_HERSHEY_SIMPLEX, 0.6, ink, 1,
                cv::LINE_AA);

  bool written = false;
  try {
    written = cv::imwrite(png.string(), image);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(png.string() + ": cannot write PNG: " + e.what());
  }
  if (!written) throw std::runtime_error(png.string() + ": cannot write PNG");
}

}  // namespace navgraph::mapping
