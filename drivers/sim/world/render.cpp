#include "sim/world/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "navgraph/base/violation.hpp"

namespace navgraph::sim {
namespace {

using Vec = Eigen::Vector2d;

cv::Scalar Bgr(const Rgb& c) { return cv::Scalar(c.b, c.g, c.r); }

// Fixed-point drawing: coordinates in 1/16 pixel for smooth thin shapes.
constexpr int kShift = 4;
constexpr double kSub = 1 << kShift;

class Canvas {
 public:
  Canvas(const WorldDescription& w, double ppm) : min_(w.min), max_(w.max), ppm_(ppm) {
    const int cols = static_cast<int>(std::lround((max_.x() - min_.x()) * ppm));
    const int rows = static_cast<int>(std::lround((max_.y() - min_.y()) * ppm));
    image_ = cv::Mat(rows, cols, CV_8UC3, Bgr(kGroundColour));
  }

  cv::Point2d Pixel(const Vec& p) const {
    return {(p.x() - min_.x()) * ppm_, (max_.y() - p.y()) * ppm_};
  }
  cv::Point Fixed(const Vec& p) const {
    const cv::Point2d q = Pixel(p);
    return {static_cast<int>(std::lround(q.x * kSub)), static_cast<int>(std::lround(q.y * kSub))};
  }
  std::vector<cv::Point> FixedRing(const std::vector<Vec>& ring) const {
    std::vector<cv::Point> out;
    out.reserve(ring.size());
    for (const Vec& p : ring) out.push_back(Fixed(p));
    return out;
  }
  int Px(double metres) const { return std::max(1, static_cast<int>(std::lround(metres * ppm_))); }

  void FillPolygon(const std::vector<std::vector<Vec>>& rings, const cv::Scalar& colour) {
    std::vector<std::vector<cv::Point>> pts;
    for (const auto& r : rings) {
      if (r.size() >= 3) pts.push_back(FixedRing(r));
    }
    if (!pts.empty()) cv::fillPoly(image_, pts, colour, cv::LINE_AA, kShift);
  }
  void Outline(const std::vector<Vec>& ring, const cv::Scalar& colour, bool closed, int px = 1) {
    if (ring.size() < 2) return;
    std::vector<std::vector<cv::Point>> pts{FixedRing(ring)};
    cv::polylines(image_, pts, closed, colour, px, cv::LINE_AA, kShift);
  }
  // A band of the given width along a polyline, with round joins.
  void Band(const std::vector<Vec>& line, double width, const cv::Scalar& colour) {
    for (size_t i = 0; i + 1 < line.size(); ++i) {
      const Vec d = line[i + 1] - line[i];
      if (d.norm() < 1e-9) continue;
      const Vec n = Vec(-d.y(), d.x()).normalized() * (0.5 * width);
      const std::vector<Vec> quad{line[i] - n, line[i + 1] - n, line[i + 1] + n, line[i] + n};
      cv::fillConvexPoly(image_, FixedRing(quad), colour, cv::LINE_AA, kShift);
    }
    for (size_t i = 1; i + 1 < line.size(); ++i) Disc(line[i], 0.5 * width, colour);
  }
  void Disc(const Vec& c, double r, const cv::Scalar& colour) {
    cv::circle(image_, Fixed(c), std::max(1, static_cast<int>(std::lround(r * ppm_ * kSub))),
               colour, cv::FILLED, cv::LINE_AA, kShift);
  }
  cv::Mat& image() { return image_; }

 private:
  Vec min_, max_;
  double ppm_;
  cv::Mat image_;
};

// Hershey fonts are ASCII: "©" becomes "(c)", other non-ASCII characters "?".
std::string Ascii(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      out += static_cast<char>(c);
    } else if (c == 0xC2 && i + 1 < s.size() && static_cast<unsigned char>(s[i + 1]) == 0xA9) {
      out += "(c)";
      ++i;
    } else if ((c & 0xC0) == 0xC0) {
      out += '?';
    }
  }
  return out;
}

void Label(cv::Mat& img, const std::string& text, cv::Point org, double scale) {
  int base = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
  cv::rectangle(
      img, cv::Rect(org.x - 3, org.y - size.height - 4, size.width + 6, size.height + base + 6),
      cv::Scalar(255, 255, 255), cv::FILLED);
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(20, 20, 20), 1,
              cv::LINE_AA);
}

void DrawRoads(Canvas& cv_, const WorldDescription& w, bool markings) {
  for (const Road& r : w.roads) {
    if (r.sidewalk_width > 0.0) {
      cv_.Band(r.centerline, r.carriageway_width() + 2.0 * r.sidewalk_width, Bgr(kSidewalkColour));
    }
  }
  for (const Road& r : w.roads) {
    const Rgb c = r.kind == RoadKind::kPedestrian ? kPavingColour : kCarriagewayColour;
    cv_.Band(r.centerline, r.carriageway_width(), Bgr(c));
  }
  if (!markings) return;
  for (const Road& r : w.roads) {
    if (r.kind == RoadKind::kPedestrian || r.lanes < 2) continue;
    // Lane lines as dashes: 3 m paint, 5 m gap; the centre line solid on ≥ 4 lanes.
    for (int k = 1; k < r.lanes; ++k) {
      const double off = (k - 0.5 * r.lanes) * r.lane_width;
      const bool centre = !r.oneway && 2 * k == r.lanes;
      for (size_t i = 0; i + 1 < r.centerline.size(); ++i) {
        const Vec a = r.centerline[i], b = r.centerline[i + 1];
        const double len = (b - a).norm();
        if (len < 1e-9) continue;
        const Vec d = (b - a) / len, n(-d.y(), d.x());
        // Keep the paint out of the intersections at the segment's ends.
        const double keep = 0.5 * r.carriageway_width() + 6.0;
        const double dash = centre && r.lanes >= 4 ? len : 3.0, gap = 5.0;
        for (double s = keep; s + 0.5 < len - keep; s += dash + gap) {
          const double e = std::min(s + dash, len - keep);
          std::vector<Vec> seg{a + d * s + n * off, a + d * e + n * off};
          cv_.Outline(seg, cv::Scalar(235, 235, 235), false, std::max(1, cv_.Px(0.15)));
        }
      }
    }
  }
}

void DrawCrossings(Canvas& cv_, const WorldDescription& w) {
  for (const Crossing& x : w.crossings) {
    const Vec u = x.along.normalized(), v(-u.y(), u.x());
    // Zebra: bars along the road, 0.5 m wide, 0.5 m apart, across the road.
    const double bar = 0.5;
    for (double s = -0.5 * x.length + 0.25; s + bar <= 0.5 * x.length; s += 2.0 * bar) {
      const std::vector<Vec> quad{
          x.center + u * s - v * (0.5 * x.width), x.center + u * (s + bar) - v * (0.5 * x.width),
          x.center + u * (s + bar) + v * (0.5 * x.width), x.center + u * s + v * (0.5 * x.width)};
      cv::fillConvexPoly(cv_.image(), cv_.FixedRing(quad), Bgr(kCrossingColour), cv::LINE_AA,
                         kShift);
    }
  }
}

void DrawProps(Canvas& cv_, const WorldDescription& w) {
  for (const Prop& p : w.props) {
    const Vec u(std::cos(p.heading), std::sin(p.heading)), v(-u.y(), u.x());
    switch (p.kind) {
      case PropKind::kTree:
        cv_.Disc(p.position, p.size[2], cv::Scalar(60, 120, 40));
        cv_.Disc(p.position, std::max(0.35, p.size[1]), cv::Scalar(30, 60, 90));
        break;
      case PropKind::kPole:
        cv_.Disc(p.position, std::max(0.4, p.size[1]), cv::Scalar(30, 30, 30));
        break;
      case PropKind::kBollard:
        cv_.Disc(p.position, std::max(0.25, p.size[1]), cv::Scalar(40, 40, 160));
        break;
      case PropKind::kBench:
      case PropKind::kParkedCar: {
        const double hl = 0.5 * p.size[0], hw = 0.5 * p.size[1];
        const std::vector<Vec> quad{p.position - u * hl - v * hw, p.position + u * hl - v * hw,
                                    p.position + u * hl + v * hw, p.position - u * hl + v * hw};
        // Car colours vary with the instance id.
        static constexpr int kCar[][3] = {{180, 60, 50}, {60, 90, 170}, {220, 220, 220},
                                          {40, 40, 40},  {80, 150, 90}, {190, 170, 60}};
        const auto& k = kCar[p.id % 6];
        const cv::Scalar c =
            p.kind == PropKind::kBench ? cv::Scalar(40, 80, 140) : cv::Scalar(k[0], k[1], k[2]);
        cv::fillConvexPoly(cv_.image(), cv_.FixedRing(quad), c, cv::LINE_AA, kShift);
        if (p.kind == PropKind::kParkedCar) {
          cv_.Outline(quad, cv::Scalar(20, 20, 20), true);
        }
        break;
      }
    }
  }
}

void ScaleBar(cv::Mat& img, double ppm) {
  // The largest of 10, 20, 50, 100, 200, 500 m that fits a fifth of the width.
  double len = 10.0;
  for (double c : {20.0, 50.0, 100.0, 200.0, 500.0, 1000.0}) {
    if (c * ppm <= 0.2 * img.cols) len = c;
  }
  const int px = static_cast<int>(std::lround(len * ppm));
  const cv::Point o(12, img.rows - 14);
  cv::rectangle(img, cv::Rect(o.x - 6, o.y - 26, px + 60, 36), cv::Scalar(255, 255, 255),
                cv::FILLED);
  cv::rectangle(img, cv::Rect(o.x, o.y - 5, px / 2, 5), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::rectangle(img, cv::Rect(o.x, o.y - 5, px, 5), cv::Scalar(0, 0, 0), 1);
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g m", len);
  cv::putText(img, buf, cv::Point(o.x, o.y - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  // North arrow.
  const cv::Point n(o.x + px + 30, o.y);
  cv::arrowedLine(img, n, cv::Point(n.x, n.y - 20), cv::Scalar(0, 0, 0), 2, cv::LINE_AA, 0, 0.4);
  cv::putText(img, "N", cv::Point(n.x + 5, n.y - 10), cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

}  // namespace

void RenderTopDown(const WorldDescription& world, const RenderOptions& options,
                   const std::string& png_path) {
  const double ppm = options.pixels_per_metre;
  if (!(ppm > 0.0)) {
    throw std::invalid_argument("RenderTopDown: " +
                                base::Violation("pixels_per_metre", ppm, "pixels_per_metre > 0"));
  }
  const Vec extent = (world.max - world.min) * ppm;
  if (!(extent.x() >= 16.0 && extent.y() >= 16.0)) {
    throw std::invalid_argument(
        "RenderTopDown: the world's bounds give a picture under 16 pixels; set "
        "WorldDescription min/max");
  }
  if (extent.x() > 20000.0 || extent.y() > 20000.0) {
    throw std::invalid_argument("RenderTopDown: picture over 20000 pixels (" +
                                std::to_string(extent.x()) + " x " + std::to_string(extent.y()) +
                                "); lower pixels_per_metre");
  }
  Canvas canvas(world, ppm);

  for (const Area& a : world.areas) {
    Rgb c = kPavingColour;
    if (a.surface == Surface::kGrass) c = kGrassColour;
    if (a.surface == Surface::kGravel) c = kGravelColour;
    if (a.surface == Surface::kAsphalt) c = kCarriagewayColour;
    if (a.surface == Surface::kPaint) c = kCrossingColour;
    std::vector<std::vector<Vec>> rings{a.polygon.outer};
    rings.insert(rings.end(), a.polygon.holes.begin(), a.polygon.holes.end());
    canvas.FillPolygon(rings, Bgr(c));
  }
  DrawRoads(canvas, world, options.lane_markings);
  DrawCrossings(canvas, world);
  for (const Building& b : world.buildings) {
    std::vector<std::vector<Vec>> rings{b.footprint.outer};
    rings.insert(rings.end(), b.footprint.holes.begin(), b.footprint.holes.end());
    canvas.FillPolygon(rings, Bgr(kBuildingColour));
    for (const auto& r : rings) canvas.Outline(r, Bgr(kBuildingOutlineColour), true);
  }
  DrawProps(canvas, world);

  const int thin = std::max(1, canvas.Px(0.4));
  for (const auto& t : options.pedestrian_tracks) {
    canvas.Outline(t, cv::Scalar(220, 90, 30), false, thin);
  }
  for (const auto& t : options.car_tracks) canvas.Outline(t, cv::Scalar(0, 140, 255), false, thin);
  canvas.Outline(options.route, cv::Scalar(30, 30, 220), false, std::max(2, canvas.Px(0.8)));
  canvas.Outline(options.trajectory, cv::Scalar(200, 40, 200), false, std::max(1, canvas.Px(0.4)));
  if (!options.route.empty()) {
    canvas.Disc(options.route.front(), 2.0, cv::Scalar(30, 160, 30));
    canvas.Disc(options.route.back(), 2.0, cv::Scalar(30, 30, 220));
  }

  cv::Mat& img = canvas.image();
  if (!options.title.empty()) Label(img, Ascii(options.title), cv::Point(10, 24), 0.6);
  const std::string attribution = Ascii(world.georeference.attribution);
  if (!attribution.empty()) {
    int base = 0;
    const cv::Size s = cv::getTextSize(attribution, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &base);
    Label(img, attribution, cv::Point(img.cols - s.width - 10, img.rows - 10), 0.4);
  }
  ScaleBar(img, ppm);

  bool ok = false;
  std::string why;
  try {
    ok = cv::imwrite(png_path, img);
  } catch (const cv::Exception& e) {
    why = std::string(": ") + e.what();
  }
  if (!ok) throw std::runtime_error("RenderTopDown: cannot write " + png_path + why);
}

}  // namespace navgraph::sim
