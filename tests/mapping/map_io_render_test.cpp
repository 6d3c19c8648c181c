// Reading maps (PCD, PLY, a directory of tiles) and the top-down picture.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/cloud_io.hpp"
#include "mapping/eval/map_cloud.hpp"
#include "mapping/map_render.hpp"

namespace navgraph::mapping {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / (name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<msgs::Point> Cloud(int n, float x0) {
  std::vector<msgs::Point> c(n);
  for (int i = 0; i < n; ++i) {
    c[i].x = x0 + 0.1f * i;
    c[i].y = -2.f;
    c[i].z = 0.01f * i;
    c[i].intensity = static_cast<float>(i);
  }
  return c;
}

std::string ErrorOf(const fs::path& p) {
  try {
    ReadMapCloud(p);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(MapCloud, ReadsPcdPlyAndDirectoriesOfTiles) {
  const fs::path d = TempDir("map_cloud");
  io::WritePcd(d / "a.pcd", Cloud(10, 0.f));
  io::WritePly(d / "b.ply", Cloud(5, 100.f));
  std::ofstream(d / "notes.txt") << "ignored";
  const MapCloud pcd = ReadMapCloud(d / "a.pcd");
  ASSERT_EQ(pcd.points.size(), 10u);
  EXPECT_FLOAT_EQ(pcd.points[3].x(), 0.3f);
  EXPECT_FLOAT_EQ(pcd.intensity[3], 3.f);
  const MapCloud ply = ReadMapCloud(d / "b.ply");
  ASSERT_EQ(ply.points.size(), 5u);
  EXPECT_FLOAT_EQ(ply.points[4].x(), 100.4f);
  EXPECT_FLOAT_EQ(ply.intensity[4], 4.f);
  const MapCloud all = ReadMapCloud(d);
  EXPECT_EQ(all.points.size(), 15u);
  ASSERT_EQ(all.files.size(), 2u);
  EXPECT_EQ(all.files[0].filename(), "a.pcd");  // name order
}

TEST(MapCloud, BadInputsNameThePath) {
  const fs::path d = TempDir("map_cloud_bad");
  EXPECT_THAT(ErrorOf(d / "none.pcd"), HasSubstr("none.pcd: no such file"));
  std::ofstream(d / "m.xyz") << "1 2 3\n";
  EXPECT_THAT(ErrorOf(d / "m.xyz"), HasSubstr("m.xyz: not a map cloud"));
  EXPECT_THAT(ErrorOf(d), HasSubstr("no .pcd or .ply files"));
  std::ofstream(d / "broken.pcd") << "garbage\n";
  EXPECT_THAT(ErrorOf(d / "broken.pcd"), HasSubstr("broken.pcd"));
  io::WritePcd(d / "empty.pcd", {});
  EXPECT_TRUE(ReadMapCloud(d / "empty.pcd").points.empty());
}

TEST(MapRender, DrawsPointsTrajectoriesAndFlaggedPoints) {
  const fs::path d = TempDir("map_render");
  std::vector<Eigen::Vector3f> pts;
  for (int x = 0; x < 1000; ++x)  // 50 m × 25 m, denser than the pixels
    for (int y = 0; y < 500; ++y) pts.emplace_back(0.05f * x, 0.05f * y, 0.01f * y);
  std::vector<io::TrajectoryPoint> est, truth;
  for (int i = 0; i <= 50; ++i) {
    io::TrajectoryPoint p;
    p.stamp_ns = i;
    p.position = Eigen::Vector3d(i, 12.55, 0);  // pixel centres
    truth.push_back(p);
    p.position.y() += 2;
    est.push_back(p);
  }
  RenderConfig config;
  config.resolution = 0.1f;
  config.margin = 2.f;
  config.flagged_radius = 2;                             // radius 1 is a plus sign, not a square
  const std::vector<uint32_t> flagged{200 * 500 + 200};  // the point at (10, 10)
  RenderLayers layers;
  layers.flagged = flagged;
  const fs::path png = d / "map.png";
  RenderMapTopDown(png, pts, est, truth, config, layers);
  const cv::Mat img = cv::imread(png.string());
  ASSERT_FALSE(img.empty());
  // 50 m + 2 × 2 m margin at 0.1 m/px.
  EXPECT_EQ(img.cols, 540);
  const auto bgr = [&](double x, double y) {
    const int c = static_cast<int>((x + 2.0) / 0.1),
              r = img.rows - 1 - static_cast<int>((y + 2.0) / 0.1);
    return img.at<cv::Vec3b>(r, c);
  };
  EXPECT_EQ(bgr(20.05, 12.55), cv::Vec3b(60, 160, 20));    // the true trajectory, green
  EXPECT_EQ(bgr(20.05, 14.55), cv::Vec3b(230, 90, 30));    // the estimate, blue
  EXPECT_EQ(bgr(10.05, 10.05), cv::Vec3b(20, 20, 230));    // a flagged point, red
  EXPECT_NE(bgr(30.05, 10.05), cv::Vec3b(255, 255, 255));  // a map point, coloured
  EXPECT_EQ(bgr(5.05, 26.55), cv::Vec3b(255, 255, 255));   // the margin: nothing there

  config.color_by = RenderConfig::ColorBy::kIntensity;
  EXPECT_THROW(RenderMapTopDown(png, pts, est, truth, config), std::invalid_argument);
  EXPECT_THROW(RenderMapTopDown(d / "e.png", {}, {}, {}), std::invalid_argument);
  EXPECT_THROW(RenderMapTopDown("/no/such/dir/x.png", pts, est, truth), std::runtime_error);
  RenderConfig bad;
  bad.max_size = 1;
  EXPECT_NE(Validate(bad).find("max_size = 1"), std::string::npos);
  EXPECT_EQ(Validate(RenderConfig{}), "");
}

}  // namespace
}  // namespace navgraph::mapping
