// The candidate gates, the cluster truth and the top-down pictures.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "perception/front_end.hpp"
#include "perception/human_candidates.hpp"
#include "perception/top_down.hpp"
#include "perception/training/labelled_scans.hpp"

namespace navgraph::perception {
namespace {

using msgs::Point;

Point P(float x, float y, float z) {
  Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

// A box of points (x, y, z extents) centred at (cx, cy), standing on z0, rotated by yaw.
std::vector<Point> Box(float cx, float cy, float z0, float lx, float ly, float lz, float yaw,
                       uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f), h(0.f, 1.f);
  std::vector<Point> out;
  const float c = std::cos(yaw), s = std::sin(yaw);
  for (int i = 0; i < 400; ++i) {
    const float a = u(rng) * lx, b = u(rng) * ly;
    out.push_back(P(cx + c * a - s * b, cy + s * a + c * b, z0 + h(rng) * lz));
  }
  // The extreme corners, so that the extents are exact.
  for (float sa : {-0.5f, 0.5f}) {
    for (float sb : {-0.5f, 0.5f}) {
      const float a = sa * lx, b = sb * ly;
      out.push_back(P(cx + c * a - s * b, cy + s * a + c * b, z0));
      out.push_back(P(cx + c * a - s * b, cy + s * a + c * b, z0 + lz));
    }
  }
  return out;
}

std::vector<uint32_t> All(size_t n) {
  std::vector<uint32_t> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = uint32_t(i);
  return v;
}

TEST(DescribeCluster, ExtentsOfARotatedBox) {
  const auto pts = Box(5.f, 2.f, -1.5f, 1.2f, 0.4f, 1.7f, 0.6f);
  const ClusterShape s = DescribeCluster(pts, All(pts.size()));
  EXPECT_EQ(s.points, pts.size());
  // The principal axis of a random sample is a little off the box's: the extents along it
  // grow by at most (length + width) * sin(error).
  EXPECT_NEAR(s.length, 1.2f, 0.035);
  EXPECT_NEAR(s.width, 0.4f, 0.035);
  EXPECT_GE(s.length, 1.2f - 1e-4);
  EXPECT_GE(s.width, 0.4f - 1e-4);
  EXPECT_NEAR(std::fmod(s.yaw + 2 * M_PI, M_PI), 0.6, 0.05);
  EXPECT_NEAR(s.min.z(), -1.5f, 1e-5);
  EXPECT_NEAR(s.max.z(), 0.2f, 1e-5);
  EXPECT_NEAR(s.centroid.x(), 5.f, 0.05);
  EXPECT_NEAR(s.range, std::hypot(s.centroid.x(), s.centroid.y()), 1e-5);
}

TEST(DescribeCluster, IgnoresNonFinitePointsAndHandlesNone) {
  std::vector<Point> pts = {P(1, 1, 0), P(NAN, 0, 0), P(1, 2, INFINITY), P(2, 1, 1)};
  const ClusterShape s = DescribeCluster(pts, All(pts.size()));
  EXPECT_EQ(s.points, 2u);
  EXPECT_FLOAT_EQ(s.centroid.x(), 1.5f);
  const std::vector<Point> bad = {P(NAN, NAN, NAN)};
  EXPECT_EQ(DescribeCluster(bad, All(1)).points, 0u);
  EXPECT_EQ(DescribeCluster(pts, {}).points, 0u);
}

TEST(IsCandidate, PersonPassesWallCarAndAwningDoNot) {
  const CandidateConfig config;
  ASSERT_EQ(Validate(config), "");
  auto shape = [](const std::vector<Point>& p) { return DescribeCluster(p, All(p.size())); };
  EXPECT_TRUE(IsCandidate(shape(Box(6, 0, -1.5f, 0.5f, 0.3f, 1.75f, 0.3f)), config));
  EXPECT_FALSE(IsCandidate(shape(Box(6, 0, -1.5f, 8.f, 0.3f, 3.f, 0.f)), config));     // wall
  EXPECT_FALSE(IsCandidate(shape(Box(6, 0, -1.2f, 4.2f, 1.8f, 1.5f, 0.f)), config));   // car
  EXPECT_FALSE(IsCandidate(shape(Box(6, 0, 0.6f, 0.8f, 0.8f, 0.6f, 0.f)), config));    // awning
  EXPECT_FALSE(IsCandidate(shape(Box(60, 0, -1.5f, 0.5f, 0.3f, 1.7f, 0.f)), config));  // far
  CandidateConfig bad = config;
  bad.max_height = 0.1f;
  EXPECT_NE(Validate(bad).find("max_height"), std::string::npos);
}

TEST(TruthOf, MajorityLabelInstanceAndPedestrianShare) {
  LabelledScan scan;
  scan.labels = {7, 7, 7, 3, 3, 1};
  scan.instances = {42, 42, 43, 9, 9, 0};
  const std::vector<uint32_t> cluster = {0, 1, 2, 3};
  const ClusterTruth t = TruthOf(scan, {}, cluster);
  EXPECT_EQ(t.label, 7);
  EXPECT_FLOAT_EQ(t.purity, 0.75f);
  EXPECT_EQ(t.instance, 42u);
  EXPECT_FLOAT_EQ(t.instance_share, 0.5f);
  EXPECT_EQ(t.pedestrian_points, 3u);
  // Through an index map (e.g. the ground removal's obstacle indices).
  const std::vector<uint32_t> map = {3, 4, 0};
  const std::vector<uint32_t> c2 = {0, 1, 2};
  const ClusterTruth t2 = TruthOf(scan, map, c2);
  EXPECT_EQ(t2.label, 3);
  EXPECT_EQ(t2.pedestrian_points, 1u);
  EXPECT_EQ(TruthOf(scan, {}, {}).points, 0u);
}

TEST(TopDownImage, DrawsWhereThePointsAreAndWritesAPng) {
  TopDownView view;
  view.half_size = 10.f;
  view.resolution = 0.1f;
  TopDownImage image(view);
  EXPECT_EQ(image.width(), 200);
  const std::vector<Point> pts = {P(5.f, 0.f, 0.f)};  // 5 m ahead: above the centre
  image.DrawPoints(pts, Rgb{255, 0, 0}, 2);
  msgs::Grid2D grid;
  grid.width = 2;
  grid.height = 1;
  grid.resolution = 1.f;
  grid.origin = {-8.0, -8.0};
  grid.cells = {0.9f, 0.1f};
  image.DrawGrid(grid, 0.5f, Rgb{0, 0, 0}, Rgb{200, 255, 200});
  image.DrawBox(0.f, 5.f, 1.f, 0.5f, 0.f, Rgb{0, 0, 255});
  image.DrawFrame();
  const auto path = std::filesystem::temp_directory_path() /
                    ("navgraph_topdown_" + std::to_string(::getpid()) + ".png");
  image.Write(path);
  const cv::Mat m = cv::imread(path.string());
  std::filesystem::remove(path);
  ASSERT_EQ(m.cols, 200);
  // x = 5, y = 0 -> column 100, row 50; red in BGR.
  const cv::Vec3b red = m.at<cv::Vec3b>(50, 100);
  EXPECT_EQ(red[2], 255);
  EXPECT_EQ(red[0], 0);
  // The occupied cell x in [-8, -7), y in [-8, -7) -> rows 170..180, columns 170..180.
  EXPECT_EQ(m.at<cv::Vec3b>(175, 175)[0], 0);
  EXPECT_THROW(TopDownImage(TopDownView{.half_size = -1.f}), std::invalid_argument);
  EXPECT_THROW(image.Write("/nonexistent/dir/x.png"), std::runtime_error);
}

// The tracker's view of a revolution: only candidate clusters, in order, each with the
// probability of its own feature row and an index into the copied candidate clusters.
TEST(CandidateObservationsTest, KeepsCandidatesInOrderWithTheirRowsProbability) {
  FrontEndFrame frame;
  const std::vector<uint32_t> a{0, 1}, b{2}, c{3, 4, 5};
  frame.clusters.Add(a);
  frame.clusters.Add(b);
  frame.clusters.Add(c);
  frame.shapes.resize(3);
  frame.shapes[0].centroid = Eigen::Vector3f(1, 0, 0);
  frame.shapes[2].centroid = Eigen::Vector3f(3, 0, 0);
  frame.shapes[2].min = Eigen::Vector3f(2.8f, -0.2f, -1.5f);
  frame.shapes[2].max = Eigen::Vector3f(3.2f, 0.3f, 0.2f);
  frame.feature_row = {1, -1, 0};  // the third cluster's features are row 0
  const std::vector<double> probabilities{0.9, 0.2};
  std::vector<Observation> observations(5);  // stale content is cleared
  Clusters candidates;
  candidates.Add(b);
  CandidateObservations(frame, probabilities, &observations, &candidates);
  ASSERT_EQ(observations.size(), 2u);
  ASSERT_EQ(candidates.size(), 2u);
  EXPECT_FLOAT_EQ(observations[0].probability, 0.2f);  // cluster a, row 1
  EXPECT_FLOAT_EQ(observations[1].probability, 0.9f);  // cluster c, row 0
  EXPECT_EQ(observations[0].cluster, 0u);
  EXPECT_EQ(observations[1].cluster, 1u);
  EXPECT_TRUE(observations[1].candidate);
  EXPECT_FLOAT_EQ(observations[1].centroid.x(), 3.f);
  EXPECT_NEAR(observations[1].size.y(), 0.5f, 1e-6f);
  EXPECT_EQ(candidates[1].size(), 3u);
  EXPECT_EQ(candidates[0][1], 1u);
}

}  // namespace
}  // namespace navgraph::perception
