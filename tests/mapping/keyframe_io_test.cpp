// Keyframes on disk (keyframe_io.hpp): what is written reads back exactly, and a malformed
// index is an error naming its file and line.

#include "mapping/keyframe_io.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace navgraph::mapping {
namespace {

namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / name;
  fs::remove_all(dir);
  return dir;
}

std::vector<MapBuilder::Keyframe> Sample() {
  std::vector<MapBuilder::Keyframe> out;
  for (uint64_t id : {0u, 1u, 5u}) {
    MapBuilder::Keyframe k;
    k.id = id;
    k.stamp_ns = 1'700'000'000'000'000'000 + int64_t(id) * 123'456'789;
    k.pose.translate(Eigen::Vector3d(1.0 + id, -2.5 * id, 0.1));
    k.pose.rotate(Eigen::AngleAxisd(0.3 * id, Eigen::Vector3d(0.1, 0.2, 1).normalized()));
    for (int i = 0; i < 10 + int(id); ++i) {
      msgs::Point p;
      p.x = 0.1f * i;
      p.y = -0.37f * i;
      p.z = 1.0f / (i + 1);
      p.intensity = float(i);
      p.ring = uint16_t(i % 32);
      p.label = uint16_t(i % 3);
      k.cloud.push_back(p);
    }
    out.push_back(std::move(k));
  }
  return out;
}

void WriteIndex(const fs::path& dir, const std::string& text) {
  std::ofstream(dir / "index.txt") << text;
}

TEST(KeyframeIoTest, RoundTripIsExact) {
  const fs::path dir = Fresh("keyframe_io_round_trip");
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translate(Eigen::Vector3d(0.3, 0, 1.5));
  const auto written = Sample();
  WriteKeyframes(dir, mount, written);
  const KeyframeSet read = ReadKeyframes(dir);
  EXPECT_TRUE(read.mount.isApprox(mount, 1e-15));
  ASSERT_EQ(read.keyframes.size(), written.size());
  for (size_t i = 0; i < written.size(); ++i) {
    EXPECT_EQ(read.keyframes[i].id, written[i].id);
    EXPECT_EQ(read.keyframes[i].stamp_ns, written[i].stamp_ns);
    EXPECT_LT((read.keyframes[i].pose.matrix() - written[i].pose.matrix()).norm(), 1e-14);
    ASSERT_EQ(read.keyframes[i].cloud.size(), written[i].cloud.size());
    for (size_t j = 0; j < written[i].cloud.size(); ++j) {
      EXPECT_EQ(read.keyframes[i].cloud[j].x, written[i].cloud[j].x);
      EXPECT_EQ(read.keyframes[i].cloud[j].label, written[i].cloud[j].label);
      EXPECT_EQ(read.keyframes[i].cloud[j].ring, written[i].cloud[j].ring);
    }
  }
  // A second write with fewer keyframes leaves no stale cloud behind.
  WriteKeyframes(dir, mount, std::span(written).first(1));
  EXPECT_FALSE(fs::exists(dir / "kf_000005.pcd"));
  EXPECT_EQ(ReadKeyframes(dir).keyframes.size(), 1u);
  fs::remove_all(dir);
}

TEST(KeyframeIoTest, WritesABuildersSpilledKeyframesInPlace) {
  const fs::path dir = Fresh("keyframe_io_spilled");
  MapBuilderConfig c;
  c.spill_dir = dir;
  c.resident_keyframes = 1;
  MapBuilder builder(c);
  const auto sample = Sample();
  for (const auto& k : sample) builder.AddKeyframe(k.id, k.stamp_ns, k.pose, k.cloud);
  EXPECT_THROW(WriteKeyframes(Fresh("keyframe_io_elsewhere"), Eigen::Isometry3d::Identity(),
                              builder.keyframes()),
               std::invalid_argument);
  WriteKeyframes(dir, Eigen::Isometry3d::Identity(), builder);
  const KeyframeSet in_place = ReadKeyframes(dir);
  const fs::path other = Fresh("keyframe_io_elsewhere");
  WriteKeyframes(other, Eigen::Isometry3d::Identity(), builder);
  const KeyframeSet copied = ReadKeyframes(other);
  ASSERT_EQ(in_place.keyframes.size(), sample.size());
  ASSERT_EQ(copied.keyframes.size(), sample.size());
  for (size_t i = 0; i < sample.size(); ++i) {
    // MapBuilder drops points nearer than min_range (1 m): compare with its own clouds.
    const std::vector<msgs::Point> cloud = builder.Cloud(i);
    ASSERT_EQ(in_place.keyframes[i].cloud.size(), cloud.size());
    ASSERT_EQ(copied.keyframes[i].cloud.size(), cloud.size());
    for (size_t j = 0; j < cloud.size(); ++j) {
      EXPECT_EQ(in_place.keyframes[i].cloud[j].x, cloud[j].x);
      EXPECT_EQ(copied.keyframes[i].cloud[j].z, cloud[j].z);
    }
    EXPECT_LT((in_place.keyframes[i].pose.matrix() - sample[i].pose.matrix()).norm(), 1e-14);
  }
  EXPECT_TRUE(builder.keyframes()[0].spilled);
  EXPECT_FALSE(builder.keyframes().back().spilled);
  fs::remove_all(dir);
  fs::remove_all(other);
}

TEST(KeyframeIoTest, MalformedIndexNamesFileAndLine) {
  const fs::path dir = Fresh("keyframe_io_bad");
  EXPECT_THROW(ReadKeyframes(dir), std::runtime_error);  // no index
  WriteKeyframes(dir, Eigen::Isometry3d::Identity(), Sample());
  const std::string head = "navgraph_keyframes 1\nMOUNT 0 0 0 0 0 0 1\n";
  const std::string kf0 = "KEYFRAME 0 10 0 0 0 0 0 0 1 kf_000000.pcd\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"something 1\n", "index.txt:1: expected 'navgraph_keyframes 1'"},
      {"navgraph_keyframes 2\n", "index.txt:1: version 2"},
      {head + "POSE 1 2 3\n", "index.txt:3: unknown record 'POSE'"},
      {head + "KEYFRAME 0 10 0 0 nan 0 0 0 1 kf_000000.pcd\n", "index.txt:3: tz 'nan'"},
      {head + "KEYFRAME 0 10 0 0 0 0 0 0 0 kf_000000.pcd\n", "index.txt:3: the quaternion"},
      {head + "KEYFRAME x 10 0 0 0 0 0 0 1 kf_000000.pcd\n", "index.txt:3: id 'x'"},
      {head + "KEYFRAME 0 10 0 0 0 0 0 0 1\n", "index.txt:3: KEYFRAME: expected"},
      {head + kf0 + kf0, "index.txt:4: KEYFRAME 0: ids must increase"},
      {head + "KEYFRAME 0 10 0 0 0 0 0 0 1 kf_999.pcd\n", "kf_999.pcd does not exist"},
      {head + "KEYFRAME 0 10 0 0 0 0 0 0 1 ../x.pcd\n", "must be a name in the directory"},
      {"navgraph_keyframes 1\n" + kf0, "no MOUNT line"},
      {"# only a comment\n", "empty"},
  };
  for (const auto& [text, expected] : cases) {
    WriteIndex(dir, text);
    try {
      ReadKeyframes(dir);
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
          << "got: " << e.what() << "\nwanted: " << expected;
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace navgraph::mapping
