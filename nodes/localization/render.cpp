#include "localization/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "navgraph/base/atomic_file.hpp"

namespace navgraph::localization {

void RenderLocalization(const std::filesystem::path& png, const digital_map::ModelImage& model,
                        const std::vector<PicturePath>& paths, const std::string& title,
                        double margin, int max_side) {
  if (model.width() == 0) throw std::runtime_error(png.string() + ": no model image to draw");
  // The crop, in model pixels: the paths' bounds plus the margin, within the image.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const PicturePath& p : paths)
    for (const Eigen::Vector2d& q : p.points) {
      if (!q.allFinite()) continue;
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  if (!(lo.x() <= hi.x())) {
    lo = model.origin();
    hi = model.origin() + model.resolution() * Eigen::Vector2d(model.width(), model.height());
  }
  const double r = model.resolution();
  const int u0 = std::clamp(static_cast<int>((lo.x() - margin - model.origin().x()) / r), 0,
                            model.width() - 1);
  const int v0 = std::clamp(static_cast<int>((lo.y() - margin - model.origin().y()) / r), 0,
                            model.height() - 1);
  const int u1 = std::clamp(static_cast<int>((hi.x() + margin - model.origin().x()) / r), u0,
                            model.width() - 1);
  const int v1 = std::clamp(static_cast<int>((hi.y() + margin - model.origin().y()) / r), v0,
                            model.height() - 1);
  const int w = u1 - u0 + 1, h = v1 - v0 + 1;
  const double scale = std::min(1.0, static_cast<double>(max_side) / std::max(w, h));
  const int W = std::max(1, static_cast<int>(w * scale)),
            H = std::max(1, static_cast<int>(h * scale));
  constexpr int kHeader = 40;
  cv::Mat image(H + kHeader, W, CV_8UC3, cv::Scalar(255, 255, 255));
  // Walls: each model wall pixel of the crop, north up (row 0 at the top).
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u)
      if (model.IsWall(u, v)) {
        const int x = static_cast<int>((u - u0) * scale),
                  y = kHeader + H - 1 - static_cast<int>((v - v0) * scale);
        image.at<cv::Vec3b>(std::clamp(y, kHeader, H + kHeader - 1), std::clamp(x, 0, W - 1)) =
            cv::Vec3b(120, 120, 120);
      }
  auto pixel = [&](const Eigen::Vector2d& q) {
    const double x = ((q.x() - model.origin().x()) / r - u0) * scale;
    const double y = kHeader + H - 1 - ((q.y() - model.origin().y()) / r - v0) * scale;
    return cv::Point(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
  };
  int legend_x = 10;
  for (const PicturePath& p : paths) {
    const cv::Scalar colour(p.rgb[2], p.rgb[1], p.rgb[0]);
    if (p.dots) {
      for (const Eigen::Vector2d& q : p.points)
        if (q.allFinite()) cv::circle(image, pixel(q), 2, colour, cv::FILLED, cv::LINE_AA);
    } else {
      std::vector<cv::Point> line;
      for (const Eigen::Vector2d& q : p.points)
        if (q.allFinite()) line.push_back(pixel(q));
      if (line.size() >= 2) cv::polylines(image, line, false, colour, 2, cv::LINE_AA);
    }
    cv::rectangle(image, cv::Rect(legend_x, 26, 14, 8), colour, cv::FILLED);
    cv::putText(image, p.label, cv::Point(legend_x + 18, 35), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    legend_x += 24 + 8 * static_cast<int>(p.label.size());
  }
  cv::putText(image, title, cv::Point(10, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0),
              1, cv::LINE_AA);
  const auto failure = base::WriteFileAtomicallyByName(
      png,
      [&](const std::filesystem::path& tmp) -> std::string {
        return cv::imwrite(tmp.string(), image) ? "" : "cv::imwrite failed";
      },
      {}, ".tmp.png");
  if (failure) throw std::runtime_error(png.string() + ": " + failure->message());
}

}  // namespace navgraph::localization
