// The simulator end to end on the small scenario: what it writes, that the real decoder
// reads it, that the labels agree with the geometry, and that a seed gives the same
// bytes every run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>

#include "digital_map/digital_map.hpp"
#include "digital_map/geometry.hpp"
#include "navgraph/log/codec.hpp"
#include "navgraph/log/mcap.hpp"
#include "net/pcap_file.hpp"
#include "sim/core/scenario.hpp"
#include "sim/tools/log_writer.hpp"
#include "velodyne/hdl32e.hpp"

namespace navgraph::sim {
namespace {

namespace fs = std::filesystem;

constexpr double kSeconds = 3.0;

Scenario Small() {
  Scenario s = LoadScenario(NAVGRAPH_SOURCE_DIR "/graphs/scenarios/small.yaml");
  s.duration = kSeconds;
  return s;
}

fs::path Simulate(const std::string& name) {
  // Per process: ctest runs the tests of this file in parallel processes.
  const fs::path dir =
      fs::path(testing::TempDir()) / ("navgraph_sim_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  Simulator sim(Small());
  LogWriterOptions o;
  o.directory = dir;
  LogWriter writer(sim, o);
  sim.Run(writer);
  writer.Finish(1.0);
  return dir;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class SimRun : public testing::Test {
 protected:
  static void SetUpTestSuite() { dir_ = new fs::path(Simulate("a")); }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path* dir_;
};
fs::path* SimRun::dir_ = nullptr;

TEST_F(SimRun, WritesTheLogAndTheGroundTruth) {
  for (const char* f : {"sensors.mcap", "lidar.pcap", "world.png", "summary.json",
                        "digital_map.osm", "ground_truth/trajectory.tum", "ground_truth/lidar.tum",
                        "ground_truth/actors.csv", "ground_truth/world.json"})
    EXPECT_TRUE(fs::is_regular_file(*dir_ / f)) << f;
  log::McapReader reader(*dir_ / "sensors.mcap");
  EXPECT_TRUE(reader.complete());
  std::map<std::string, uint64_t> counts;
  reader.ReadMessages({}, [&](const log::MessageView& m) {
    ++counts[m.channel->topic];
    return true;
  });
  // 1808.4 packets/s; the sensors at their rates; 10 Hz revolutions (the first partial).
  EXPECT_NEAR(counts["/lidar/packets"], kSeconds * 1808.4, 2);
  EXPECT_NEAR(counts["/odom/odom"], kSeconds * 50, 2);
  EXPECT_NEAR(counts["/gyro/imu"], kSeconds * 100, 2);
  EXPECT_NEAR(counts["/gnss/fix"], kSeconds * 5, 1);
  EXPECT_NEAR(counts["/ground_truth/pose"], kSeconds * 100, 2);
  EXPECT_NEAR(counts["/ground_truth/labels"], kSeconds * 10 - 1, 1);
  EXPECT_NEAR(counts["/ground_truth/actors"], kSeconds * 10, 1);
  // The capture holds the same packets.
  const auto datagrams = net::ReadUdpDatagrams((*dir_ / "lidar.pcap").string());
  EXPECT_EQ(datagrams.size(), counts["/lidar/packets"]);
  for (const auto& d : datagrams) ASSERT_EQ(d.payload.size(), velodyne::kPacketBytes);
}

TEST_F(SimRun, TheDigitalMapIsTheWorldsBuildingsAndStreets) {
  // The small scenario's map is exact: every building and road, in the world's frame.
  Simulator sim(Small());
  digital_map::DigitalMapConfig config;
  config.file = (*dir_ / "digital_map.osm").string();
  config.origin =
      digital_map::LatLon{sim.world().georeference.latitude, sim.world().georeference.longitude};
  const digital_map::DigitalMap map = digital_map::LoadDigitalMap(config);
  ASSERT_EQ(map.buildings.size(), sim.world().buildings.size());
  EXPECT_EQ(map.streets.size(), sim.world().roads.size());
  // Buildings with courtyards are multipolygons, read after the plain ways: match each by
  // its centroid, then compare the vertices.
  double worst = 0;
  for (const digital_map::MapBuilding& b : map.buildings) {
    const Eigen::Vector2d c = digital_map::Centroid(b.outer);
    const Building* match = nullptr;
    for (const Building& w : sim.world().buildings)
      if ((digital_map::Centroid(w.footprint.outer) - c).norm() < 0.05) match = &w;
    ASSERT_NE(match, nullptr) << c.transpose();
    ASSERT_EQ(b.outer.size(), match->footprint.outer.size());
    EXPECT_EQ(b.holes.size(), match->footprint.holes.size());
    // The assembler may start a ring at another vertex: each vertex near one of the truth's.
    for (const Eigen::Vector2d& p : b.outer) {
      double nearest = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector2d& q : match->footprint.outer)
        nearest = std::min(nearest, (p - q).norm());
      worst = std::max(worst, nearest);
    }
  }
  EXPECT_LT(worst, 0.012);  // OSM's 7 decimals
}

TEST(SimDigitalMap, ARealisticMapMissesBuildingsAndShowsGoneOnes) {
  Scenario s = Small();
  const size_t truth = Simulator(s).world().buildings.size();
  s.world.map_errors = digital_map::RealisticMap();
  s.world.map_errors.missing_share = 0.2;
  s.world.map_errors.gone_share = 0.2;
  const Simulator sim(s);
  const digital_map::MapWithErrors& downloaded = sim.downloaded_map();
  EXPECT_GT(downloaded.missing.size(), 0u);
  EXPECT_GT(downloaded.gone.size(), 0u);
  // Gone buildings left the world; missing ones left the map.
  EXPECT_EQ(sim.world().buildings.size(), truth - downloaded.gone.size());
  EXPECT_EQ(downloaded.map.buildings.size(), truth - downloaded.missing.size());
}

TEST_F(SimRun, TheRealDecoderReadsThePacketsAndTheLabelsPairWithItsClouds) {
  log::McapReader reader(*dir_ / "sensors.mcap");
  velodyne::RevolutionAssembler assembler({}, {});
  std::vector<velodyne::Revolution> clouds;
  std::map<int64_t, std::shared_ptr<msgs::PointLabels>> labels;
  reader.ReadMessages({}, [&](const log::MessageView& m) {
    const log::MessageCodec* codec = log::FindCodec(m.schema->name, m.channel->message_encoding);
    if (m.channel->topic == "/lidar/packets") {
      auto p = std::static_pointer_cast<msgs::RawPacket>(codec->Decode(m.data));
      assembler.Add(p->data, p->header.stamp_ns, &clouds);
    } else if (m.channel->topic == "/ground_truth/labels") {
      auto l = std::static_pointer_cast<msgs::PointLabels>(codec->Decode(m.data));
      labels[l->header.stamp_ns] = l;
    }
    return true;
  });
  EXPECT_EQ(
      assembler.stats().bad_size + assembler.stats().foreign_model + assembler.stats().bad_blocks,
      0u);
  ASSERT_GE(clouds.size(), 25u);
  std::map<uint16_t, uint64_t> by_class;
  for (const auto& r : clouds) {
    auto it = labels.find(r.cloud.header.stamp_ns);
    ASSERT_NE(it, labels.end()) << "no labels for the revolution at " << r.cloud.header.stamp_ns;
    ASSERT_EQ(it->second->labels.size(), r.cloud.points.size());
    EXPECT_GT(r.cloud.points.size(), 30000u);  // a city around: most beams return
    for (size_t i = 0; i < r.cloud.points.size(); ++i) {
      const msgs::Point& p = r.cloud.points[i];
      const uint16_t l = it->second->labels[i];
      ASSERT_NE(l, 0u) << "a return without a class";
      ++by_class[l];
      // The sensor is 1.5 m above the road: the ground surfaces lie 1.5 m below it (the
      // sidewalks a kerb higher), give or take the noise and the stepped kerb raster.
      if (msgs::IsGroundLabel(l)) {
        EXPECT_NEAR(p.z, -1.45, 0.25) << "label " << l;
      }
      if (l == static_cast<uint16_t>(msgs::PointLabel::kCurb)) {
        EXPECT_NEAR(p.z, -1.45, 0.2);
      }
    }
  }
  // The scene has roads, sidewalks, curbs and buildings in view.
  using L = msgs::PointLabel;
  for (L l : {L::kRoad, L::kSidewalk, L::kCurb, L::kBuilding})
    EXPECT_GT(by_class[static_cast<uint16_t>(l)], 100u) << static_cast<int>(l);
}

TEST_F(SimRun, TheSameSeedGivesTheSameBytes) {
  const fs::path again = Simulate("b");
  for (const char* f :
       {"sensors.mcap", "lidar.pcap", "ground_truth/trajectory.tum", "ground_truth/lidar.tum",
        "ground_truth/actors.csv", "ground_truth/world.json", "world.png"})
    EXPECT_TRUE(Slurp(*dir_ / f) == Slurp(again / f)) << f << " differs between two runs";
}

}  // namespace
}  // namespace navgraph::sim
