// The voxel map (centroids, revisit update by free space, tiles) and the map builder
// (keyframes at poses, rebuild after a pose change, files).

#include "mapping/map_builder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "io/cloud_io.hpp"
#include "mapping/voxel_map.hpp"

namespace navgraph::mapping {
namespace {

using msgs::Point;

Point P(float x, float y, float z, float intensity = 0.f, uint16_t label = 0) {
  Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  p.intensity = intensity;
  p.label = label;
  return p;
}

// A wall x = x0 (y in [-w, w], z in [z0, z1]) sampled every step.
std::vector<Point> Wall(float x0, float w, float z0, float z1, float step, uint16_t label = 3) {
  std::vector<Point> out;
  for (float y = -w; y <= w; y += step)
    for (float z = z0; z <= z1; z += step) out.push_back(P(x0, y, z, 50.f, label));
  return out;
}

// A person-sized box of points at (x, y), standing on z0.
std::vector<Point> Person(float x, float y, float z0, uint16_t label = 7) {
  std::vector<Point> out;
  for (float dz = 0.f; dz <= 1.7f; dz += 0.05f)
    for (float dy = -0.2f; dy <= 0.2f; dy += 0.05f)
      out.push_back(P(x, y + dy, z0 + dz, 20.f, label));
  return out;
}

std::vector<Point> Ground(float z, float half, float step) {
  std::vector<Point> out;
  for (float x = -half; x <= half; x += step)
    for (float y = -half; y <= half; y += step) out.push_back(P(x + 0.013f, y + 0.017f, z));
  return out;
}

std::size_t CountLabel(const std::vector<Point>& points, uint16_t label) {
  return std::count_if(points.begin(), points.end(),
                       [&](const Point& p) { return p.label == label; });
}

TEST(VoxelMapTest, DefaultConfigIsValidAndBadFieldsNameThemselves) {
  EXPECT_EQ(Validate(VoxelMapConfig{}), "");
  VoxelMapConfig c;
  c.voxel_size = 0;
  c.carve_min_rays = 0;
  const std::string error = Validate(c);
  EXPECT_NE(error.find("voxel_size = 0. Violated constraint: voxel_size >= 0.001"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("carve_min_rays = 0"), std::string::npos) << error;
  EXPECT_THROW(VoxelMap{c}, std::invalid_argument);
  EXPECT_EQ(Validate(MapBuilderConfig{}), "");
  MapBuilderConfig b;
  b.map.voxel_size = -1;
  b.max_range = 0.5;
  const std::string berror = Validate(b);
  EXPECT_NE(berror.find("map.voxel_size = -1"), std::string::npos) << berror;
  EXPECT_NE(berror.find("max_range = 0.5. Violated constraint: max_range > min_range"),
            std::string::npos)
      << berror;
}

TEST(VoxelMapTest, OneCentroidPerVoxelWithMeanIntensityAndMajorityLabel) {
  VoxelMap map;  // 0.1 m
  const std::vector<Point> points{P(0.01f, 0.01f, 0.01f, 10, 3),
                                  P(0.03f, 0.05f, 0.07f, 20, 3),
                                  P(0.05f, 0.09f, 0.02f, 60, 7),
                                  P(0.25f, 0.f, 0.f, 5, 1),
                                  P(NAN, 0.f, 0.f),
                                  P(0.f, INFINITY, 0.f)};
  map.Insert(points, Eigen::Vector3d::Zero(), 1);
  ASSERT_EQ(map.size(), 2u);
  const auto out = map.Points();
  const auto it = std::find_if(out.begin(), out.end(), [](const Point& p) { return p.x < 0.1f; });
  ASSERT_NE(it, out.end());
  EXPECT_NEAR(it->x, 0.03f, 1e-6f);
  EXPECT_NEAR(it->y, 0.05f, 1e-6f);
  EXPECT_NEAR(it->z, 0.1f / 3, 1e-6f);
  EXPECT_NEAR(it->intensity, 30.f, 1e-5f);
  EXPECT_EQ(it->label, 3);
  EXPECT_EQ(map.points_inserted(), 4u);
}

TEST(VoxelMapTest, OutputDoesNotDependOnInsertionOrder) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-5.f, 5.f);
  std::vector<Point> points;
  for (int i = 0; i < 2000; ++i) points.push_back(P(u(rng), u(rng), u(rng)));
  VoxelMapConfig c;
  c.carve = false;
  VoxelMap a(c), b(c);
  a.Insert(points, Eigen::Vector3d::Zero(), 1);
  std::shuffle(points.begin(), points.end(), rng);
  b.Insert(points, Eigen::Vector3d::Zero(), 1);
  const auto pa = a.Points(), pb = b.Points();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_NEAR(pa[i].x, pb[i].x, 1e-5f);
    EXPECT_NEAR(pa[i].y, pb[i].y, 1e-5f);
    EXPECT_NEAR(pa[i].z, pb[i].z, 1e-5f);
  }
}

// Scan 1 sees a person in front of a wall; scan 2, later, sees the wall through the place
// where the person stood: the person's voxels go, the wall stays. (The wall reaches down to
// z = -3 so that every voxel of the person, standing at z = -1, has wall behind it.)
TEST(VoxelMapTest, ANewerScanErasesWhatItSeesThroughAndKeepsTheSurfaces) {
  VoxelMapConfig c;
  c.carve_ray_spacing = 0.05;  // every ray of the 0.05 m wall
  VoxelMap map(c);
  std::vector<Point> first = Wall(10.f, 3.f, -3.f, 2.f, 0.05f);
  const auto person = Person(5.f, 0.f, -1.f);
  first.insert(first.end(), person.begin(), person.end());
  map.Insert(first, Eigen::Vector3d::Zero(), 1);
  const auto before = map.Points();
  const std::size_t wall_before = CountLabel(before, 3);
  ASSERT_GT(CountLabel(before, 7), 20u);
  const std::size_t erased =
      map.Insert(Wall(10.f, 3.f, -3.f, 2.f, 0.05f), Eigen::Vector3d::Zero(), 2);
  const auto after = map.Points();
  EXPECT_EQ(CountLabel(after, 7), 0u);
  EXPECT_GT(erased, 20u);
  EXPECT_EQ(CountLabel(after, 3), wall_before);
}

TEST(VoxelMapTest, WithoutCarvingTheMapOnlyGrows) {
  VoxelMapConfig c;
  c.carve = false;
  VoxelMap map(c);
  map.Insert(Person(5.f, 0.f, -1.f), Eigen::Vector3d::Zero(), 1);
  const std::size_t n = map.size();
  EXPECT_EQ(map.Insert(Wall(10.f, 3.f, -1.f, 2.f, 0.05f), Eigen::Vector3d::Zero(), 2), 0u);
  EXPECT_EQ(CountLabel(map.Points(), 7), n);
}

// One ray through a voxel is not enough with carve_min_rays = 2, two are; a voxel that
// two scans hit needs four.
TEST(VoxelMapTest, RaysNeededGrowWithTheScansThatHitAVoxel) {
  VoxelMap map;
  const std::vector<Point> object{P(5.05f, 0.05f, 0.05f, 0, 7)};
  const std::vector<Point> behind{P(10.05f, 0.1f, 0.1f)};
  map.Insert(object, Eigen::Vector3d::Zero(), 1);
  map.Insert(behind, Eigen::Vector3d::Zero(), 2);
  EXPECT_EQ(CountLabel(map.Points(), 7), 1u);
  map.Insert(behind, Eigen::Vector3d::Zero(), 3);
  EXPECT_EQ(CountLabel(map.Points(), 7), 0u);
  map.Insert(object, Eigen::Vector3d::Zero(), 4);
  map.Insert(object, Eigen::Vector3d::Zero(), 5);
  for (uint32_t scan = 6; scan <= 8; ++scan) map.Insert(behind, Eigen::Vector3d::Zero(), scan);
  EXPECT_EQ(CountLabel(map.Points(), 7), 1u);  // 3 rays < 2 × 2
  map.Insert(behind, Eigen::Vector3d::Zero(), 9);
  EXPECT_EQ(CountLabel(map.Points(), 7), 0u);
}

// Grazing rays to the far road pass a few cm above the road near their end points; the
// clearance keeps them from eroding it, as the robot drives on.
TEST(VoxelMapTest, GrazingRaysDoNotErodeTheGround) {
  VoxelMap map;
  const auto ground = Ground(-1.5f, 25.f, 0.1f);
  map.Insert(ground, Eigen::Vector3d(0, 0, 0), 1);
  const std::size_t before = map.size();
  std::size_t erased = 0;
  for (uint32_t scan = 2; scan <= 6; ++scan) {
    erased += map.Insert(ground, Eigen::Vector3d(2.0 * scan, 0.5, 0), scan);
  }
  EXPECT_EQ(erased, 0u);
  EXPECT_GE(map.size(), before);
}

TEST(VoxelMapTest, TilesPartitionThePoints) {
  const std::vector<Point> points{P(1, 1, 0), P(49.9f, 0, 0), P(50.f, 0, 0), P(-0.1f, -70, 0),
                                  P(NAN, 0, 0)};
  const auto tiles = SplitIntoTiles(points, 50.0);
  ASSERT_EQ(tiles.size(), 3u);
  EXPECT_EQ(tiles[0].x, -1);
  EXPECT_EQ(tiles[0].y, -2);
  EXPECT_EQ(tiles[1].x, 0);
  EXPECT_EQ(tiles[1].points.size(), 2u);
  EXPECT_EQ(tiles[2].x, 1);
  EXPECT_THROW(SplitIntoTiles(points, 0.0), std::invalid_argument);
}

TEST(VoxelDownsampleTest, KeepsOnePointPerOccupiedVoxel) {
  const auto wall = Wall(3.f, 0.99f, 0.01f, 0.99f, 0.02f);
  const auto down = VoxelDownsample(wall, 0.2);
  EXPECT_EQ(down.size(), 10u * 5u);  // y: [-0.99, 0.99] -> 10 cells; z: [0.01, 0.99] -> 5
}

Eigen::Isometry3d Pose(double x, double y, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x, y, 0));
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return t;
}

// The same wall seen from two keyframes lands in one place only when their poses are
// right: moving a keyframe rebuilds the map at the new pose.
TEST(MapBuilderTest, RebuildsAtTheNewPosesAfterAPoseChange) {
  MapBuilder builder;
  const auto wall_from_0 = Wall(10.f, 3.f, -1.f, 2.f, 0.05f);  // a wall at x = 10 in the map
  const auto wall_from_2 = Wall(8.f, 3.f, -1.f, 2.f, 0.05f);   // the same, 2 m nearer
  builder.AddKeyframe(1, 100, Pose(0, 0, 0), wall_from_0);
  builder.AddKeyframe(2, 200, Pose(2.3, 0, 0), wall_from_2);  // a 0.3 m pose error
  auto spread = [&] {
    float lo = 1e9f, hi = -1e9f;
    for (const auto& p : builder.map().Points()) {
      lo = std::min(lo, p.x);
      hi = std::max(hi, p.x);
    }
    return hi - lo;
  };
  EXPECT_GT(spread(), 0.25f);  // two walls 0.3 m apart
  EXPECT_FALSE(builder.SetPose(99, Pose(0, 0, 0)));
  EXPECT_TRUE(builder.SetPose(2, Pose(2.0, 0, 0)));
  EXPECT_LT(spread(), 0.11f);  // one wall
  EXPECT_EQ(builder.rebuilds(), 1u);
  EXPECT_TRUE(builder.SetPose(2, Pose(2.0 + 1e-4, 0, 0)));  // below rebuild_translation
  EXPECT_FALSE(builder.Update());
  EXPECT_THROW(builder.AddKeyframe(2, 300, Pose(0, 0, 0), wall_from_0), std::invalid_argument);
  Eigen::Isometry3d bad = Pose(0, 0, 0);
  bad(0, 3) = NAN;
  EXPECT_THROW(builder.AddKeyframe(3, 300, bad, wall_from_0), std::invalid_argument);
}

// Built once when asked for, the map is the one the incremental builder keeps.
TEST(MapBuilderTest, DeferredBuildMakesTheSameMapOnce) {
  MapBuilderConfig deferred_config;
  deferred_config.incremental = false;
  MapBuilder incremental, deferred(deferred_config);
  for (int k = 0; k < 4; ++k) {
    const auto wall = Wall(10.f - k, 3.f, -1.f, 2.f, 0.05f);
    incremental.AddKeyframe(uint64_t(k), k * 100, Pose(k, 0, 0), wall);
    deferred.AddKeyframe(uint64_t(k), k * 100, Pose(k, 0, 0), wall);
  }
  EXPECT_EQ(deferred.rebuilds(), 0u);
  const auto a = incremental.map().Points(), b = deferred.map().Points();
  EXPECT_EQ(deferred.rebuilds(), 1u);
  EXPECT_EQ(incremental.rebuilds(), 0u);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].x, b[i].x);
    EXPECT_EQ(a[i].z, b[i].z);
  }
  EXPECT_FALSE(deferred.Update());  // nothing new since
}

// Spilled keyframes are on disk as soon as they are added, out of memory once old, and
// read back for a rebuild: the map is the one of the builder that keeps them all.
TEST(MapBuilderTest, SpilledKeyframesMakeTheSameMap) {
  const auto dir = std::filesystem::temp_directory_path() / "navgraph_map_builder_spill";
  std::filesystem::remove_all(dir);
  MapBuilderConfig spill_config;
  spill_config.spill_dir = dir;
  spill_config.resident_keyframes = 2;
  MapBuilder all, spilled(spill_config);
  for (int k = 0; k < 6; ++k) {
    const auto wall = Wall(10.f - k, 3.f, -1.f, 2.f, 0.05f);
    all.AddKeyframe(uint64_t(k), k * 100, Pose(k, 0, 0), wall);
    spilled.AddKeyframe(uint64_t(k), k * 100, Pose(k, 0, 0), wall);
    EXPECT_TRUE(std::filesystem::exists(dir / KeyframeFileName(uint64_t(k))));
  }
  for (int k = 0; k < 6; ++k) EXPECT_EQ(spilled.keyframes()[size_t(k)].spilled, k < 4) << k;
  EXPECT_TRUE(spilled.keyframes()[0].cloud.empty());
  EXPECT_LT(spilled.memory_bytes(), all.memory_bytes());
  ASSERT_EQ(spilled.Cloud(1).size(), all.keyframes()[1].cloud.size());
  EXPECT_EQ(spilled.Cloud(1)[7].y, all.keyframes()[1].cloud[7].y);
  // A pose change: both rebuild from every keyframe.
  EXPECT_TRUE(all.SetPose(0, Pose(0.2, 0, 0)));
  EXPECT_TRUE(spilled.SetPose(0, Pose(0.2, 0, 0)));
  const auto a = all.map().Points(), b = spilled.map().Points();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].x, b[i].x);
  EXPECT_THROW(spilled.Cloud(99), std::out_of_range);
  std::filesystem::remove(dir / KeyframeFileName(0));
  EXPECT_THROW(spilled.Cloud(0), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(MapBuilderTest, DropsPointsOutsideTheRanges) {
  MapBuilder builder;
  builder.AddKeyframe(1, 0, Pose(0, 0, 0),
                      std::vector<Point>{P(0.5f, 0, 0), P(5, 0, 0), P(70, 0, 0)});
  ASSERT_EQ(builder.keyframes()[0].cloud.size(), 1u);
  EXPECT_FLOAT_EQ(builder.keyframes()[0].cloud[0].x, 5.f);
}

TEST(MapBuilderTest, WritesPcdPlyAndTilesAndRemovesStaleTiles) {
  const auto dir = std::filesystem::temp_directory_path() / "navgraph_map_builder_test";
  std::filesystem::remove_all(dir);
  MapBuilderConfig c;
  c.tile_size = 10.0;
  MapBuilder builder(c);
  builder.AddKeyframe(1, 0, Pose(0, 0, 0), Wall(5.f, 8.f, -1.f, 1.f, 0.1f));
  std::filesystem::create_directories(dir / "tiles");
  io::WritePcd(dir / "tiles" / "tile_7_7.pcd", builder.keyframes()[0].cloud);  // stale
  const auto files = builder.Write(dir);
  EXPECT_TRUE(std::filesystem::exists(dir / "map.pcd"));
  EXPECT_TRUE(std::filesystem::exists(dir / "map.ply"));
  EXPECT_FALSE(std::filesystem::exists(dir / "tiles" / "tile_7_7.pcd"));
  const auto map = io::ReadPcd(dir / "map.pcd");
  EXPECT_EQ(map.size(), builder.map().size());
  std::size_t tiled = 0;
  for (const auto& f : files)
    if (f.parent_path().filename() == "tiles") tiled += io::ReadPcd(f).size();
  EXPECT_EQ(tiled, map.size());
  EXPECT_EQ(std::count_if(files.begin(), files.end(),
                          [](const auto& f) { return f.parent_path().filename() == "tiles"; }),
            2);  // y in [-8, 8] at x = 5: tiles (0, -1) and (0, 0)
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace navgraph::mapping
