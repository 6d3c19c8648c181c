// The top-down picture (drivers/sim/world/render.hpp), read back with OpenCV.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sim/world/geometry2d.hpp"
#include "sim/world/procedural_city.hpp"
#include "sim/world/render.hpp"

namespace navgraph::sim {
namespace {

using Vec = Eigen::Vector2d;

cv::Vec3b PixelAt(const cv::Mat& img, const WorldDescription& w, double ppm, const Vec& p) {
  const int col = static_cast<int>(std::floor((p.x() - w.min.x()) * ppm));
  const int row = static_cast<int>(std::floor((w.max.y() - p.y()) * ppm));
  return img.at<cv::Vec3b>(row, col);
}

void ExpectColour(const cv::Vec3b& bgr, const Rgb& c, const std::string& what) {
  EXPECT_NEAR(bgr[2], c.r, 2) << what;
  EXPECT_NEAR(bgr[1], c.g, 2) << what;
  EXPECT_NEAR(bgr[0], c.b, 2) << what;
}

TEST(RenderTest, WritesThePictureWithTheColoursOfTheWorld) {
  const WorldDescription w = GenerateCity(CityConfig{});
  RenderOptions o;
  o.pixels_per_metre = 1.5;
  o.title = "test";
  o.lane_markings = false;
  const std::string path =
      (std::filesystem::temp_directory_path() / "navgraph_sim_world_render_test.png").string();
  RenderTopDown(w, o, path);
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, std::lround((w.max.x() - w.min.x()) * 1.5));
  EXPECT_EQ(img.rows, std::lround((w.max.y() - w.min.y()) * 1.5));

  // The centre of a rectangular building without a hole, away from the corners' labels.
  int checked = 0;
  for (const auto& b : w.buildings) {
    if (b.footprint.outer.size() != 4 || !b.footprint.holes.empty()) continue;
    Vec c = Vec::Zero();
    for (const Vec& p : b.footprint.outer) c += 0.25 * p;
    if (geom::PointRingBoundaryDistance(c, b.footprint.outer) < 4.0) continue;
    if (std::abs(c.x() - w.min.x()) < 150 || std::abs(c.x() - w.max.x()) < 150) continue;
    ExpectColour(PixelAt(img, w, 1.5, c), kBuildingColour, "building " + std::to_string(b.id));
    ++checked;
  }
  EXPECT_GT(checked, 20);
  // Lawns, the square, a carriageway between junctions (off the lane lines), the ground.
  for (const auto& a : w.areas) {
    if (a.surface != Surface::kGrass && a.surface != Surface::kPaving) continue;
    Vec c = Vec::Zero();
    for (const Vec& p : a.polygon.outer) c += p / static_cast<double>(a.polygon.outer.size());
    ExpectColour(PixelAt(img, w, 1.5, c),
                 a.surface == Surface::kGrass ? kGrassColour : kPavingColour, "area");
  }
  const Road& r = w.roads[0];
  const Vec mid = 0.5 * (r.centerline[1] + r.centerline[2]);
  const Vec d = (r.centerline[2] - r.centerline[1]).normalized();
  ExpectColour(PixelAt(img, w, 1.5, mid + Vec(d.y(), -d.x()) * (0.5 * r.lane_width)),
               kCarriagewayColour, "carriageway");
  ExpectColour(
      PixelAt(img, w, 1.5,
              mid + Vec(d.y(), -d.x()) * (0.5 * r.carriageway_width() + 0.5 * r.sidewalk_width)),
      kSidewalkColour, "sidewalk");
  ExpectColour(PixelAt(img, w, 1.5, w.max - Vec(3, 3)), kGroundColour, "ground");
  std::filesystem::remove(path);
}

TEST(RenderTest, ErrorsNameThePath) {
  const WorldDescription w = GenerateCity(CityConfig{});
  try {
    RenderTopDown(w, RenderOptions{}, "/nonexistent-dir/city.png");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/city.png"), std::string::npos);
  }
  RenderOptions bad;
  bad.pixels_per_metre = 0.0;
  EXPECT_THROW(RenderTopDown(w, bad, "/tmp/x.png"), std::invalid_argument);
  EXPECT_THROW(RenderTopDown(WorldDescription{}, RenderOptions{}, "/tmp/x.png"),
               std::invalid_argument);
}

}  // namespace
}  // namespace navgraph::sim
