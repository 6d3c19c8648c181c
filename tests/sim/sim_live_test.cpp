// `navgraph sim --live` over loopback: the HDL-32E packets come at the sensor's rate and
// decode, the wheel/gyro lines parse, the GNSS server serves NMEA; and the same graph
// runs on the live simulator and on the log it writes; the mapping graph builds a map
// from the live simulator.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "navgraph/log/mcap.hpp"
#include "net/udp_socket.hpp"
#include "odometry/protocol.hpp"
#include "support/process.hpp"
#include "velodyne/hdl32e.hpp"

namespace navgraph::sim {
namespace {

namespace fs = std::filesystem;
using testing_support::FreePort;
using testing_support::Spawn;
using testing_support::Wait;
using Clock = std::chrono::steady_clock;

constexpr char kSmall[] = NAVGRAPH_SOURCE_DIR "/graphs/scenarios/small.yaml";
constexpr char kGraph[] = NAVGRAPH_SOURCE_DIR "/graphs/sim_ground_removal.yaml";
constexpr char kMapping[] = NAVGRAPH_SOURCE_DIR "/graphs/mapping.yaml";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Url(uint16_t port) { return "udp://127.0.0.1:" + std::to_string(port); }

size_t Files(const fs::path& dir) {
  if (!fs::is_directory(dir)) return 0;
  return static_cast<size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

// graph_file run live against `navgraph sim --live` over loopback: the graph first,
// listening; then the simulator for `seconds`; then, after `settle_ms` for the graph to
// drain, a stop (SIGINT), which writes its outputs. Logs in dir/graph.log and dir/sim.log.
void RunGraphOnLiveSimulator(const char* graph_file, const fs::path& dir, const char* seconds,
                             const std::vector<std::string>& sets, int settle_ms) {
  const uint16_t lidar = FreePort(SOCK_DGRAM), wheels = FreePort(SOCK_DGRAM),
                 gyro = FreePort(SOCK_DGRAM);
  std::vector<std::string> args = {"run",   graph_file,
                                   "--out", (dir / "live").string(),
                                   "--set", "lidar_url=" + Url(lidar),
                                   "--set", "odom_url=" + Url(wheels),
                                   "--set", "gyro_url=" + Url(gyro)};
  for (const auto& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  args.push_back("-q");
  const pid_t graph = Spawn(args, dir / "graph.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(settle_ms));
  const pid_t sim =
      Spawn({"sim", kSmall, "--live", "--duration", seconds, "--lidar-url", Url(lidar),
             "--wheel-url", Url(wheels), "--gyro-url", Url(gyro), "--gnss-listen", ""},
            dir / "sim.log");
  EXPECT_EQ(Wait(sim), 0) << Slurp(dir / "sim.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(settle_ms));
  kill(graph, SIGINT);
  EXPECT_EQ(Wait(graph), 130) << Slurp(dir / "graph.log");
}

TEST(SimLive, PacketsComeAtTheSensorRateAndDecode) {
  const fs::path dir = fs::path(testing::TempDir()) / "navgraph_sim_live";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const uint16_t lidar = FreePort(SOCK_DGRAM), wheels = FreePort(SOCK_DGRAM);
  net::UdpReceiverConfig rc;
  rc.bind = {"127.0.0.1", lidar};
  net::UdpReceiver packets(rc);
  rc.bind = {"127.0.0.1", wheels};
  net::UdpReceiver lines(rc);
  const pid_t pid =
      Spawn({"sim", kSmall, "--live", "--duration", "3", "--lidar-url", Url(lidar), "--wheel-url",
             Url(wheels), "--gyro-url", Url(FreePort(SOCK_DGRAM)), "--gnss-listen", ""},
            dir / "sim.log");
  velodyne::PacketDecoder decoder;
  std::vector<msgs::Point> points;
  size_t count = 0, odometry = 0;
  Clock::time_point first, last;
  net::ReceivedDatagram d;
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < give_up) {
    if (packets.Receive(std::chrono::milliseconds(500), &d)) {
      const auto now = Clock::now();
      if (count++ == 0) first = now;
      last = now;
      velodyne::DecodedPacket info;
      ASSERT_EQ(decoder.Decode(d.payload, &points, &info),
                velodyne::DecodedPacket::Status::kDecoded);
    } else if (count > 0) {
      break;  // the simulation ended
    }
    while (lines.Receive(std::chrono::milliseconds(0), &d)) {
      std::string text(d.payload.begin(), d.payload.end());
      while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
      EXPECT_TRUE(odometry::ParseRecord(text, true).record.has_value()) << text;
      ++odometry;
    }
  }
  EXPECT_EQ(Wait(pid), 0) << Slurp(dir / "sim.log");
  // 3 s of the sensor: 1808.4 packets/s, paced on the wall clock (never faster; a busy
  // machine may run late, the sim catches up without dropping).
  EXPECT_NEAR(static_cast<double>(count), 3 * 1808.4, 3.0);
  const double seconds = std::chrono::duration<double>(last - first).count();
  EXPECT_GT(seconds, 2.9);
  EXPECT_LT(seconds, 6.0);
  EXPECT_GT(points.size(), count * 200);
  EXPECT_GE(odometry, 140u);  // 50 Hz
}

TEST(SimLive, TheSameGraphRunsOnTheLiveSimulatorAndOnItsLog) {
  const fs::path dir = fs::path(testing::TempDir()) / "navgraph_sim_live_graph";
  fs::remove_all(dir);
  fs::create_directories(dir);
  RunGraphOnLiveSimulator(kGraph, dir, "2", {"every=1"}, 500);
  // ~20 revolutions, the first partial: obstacles and ground of each.
  EXPECT_GE(Files(dir / "live" / "obstacles"), 15u) << Slurp(dir / "graph.log");
  EXPECT_GE(Files(dir / "live" / "ground"), 15u);

  // The same graph file on the log of the same scenario.
  ASSERT_EQ(Wait(Spawn({"sim", kSmall, "--out", (dir / "log").string(), "--duration", "2",
                        "--no-pcap", "-q"},
                       dir / "sim2.log")),
            0)
      << Slurp(dir / "sim2.log");
  ASSERT_EQ(Wait(Spawn({"run", kGraph, "--replay", (dir / "log" / "sensors.mcap").string(),
                        "--fast", "--out", (dir / "replay").string(), "--set", "every=1", "-q"},
                       dir / "replay.log")),
            0)
      << Slurp(dir / "replay.log");
  // Every revolution of the log: as many as the simulator labelled (its ground truth goes
  // through a decoder configured as the graph's).
  const auto summary = nlohmann::json::parse(Slurp(dir / "log" / "summary.json"));
  EXPECT_EQ(Files(dir / "replay" / "obstacles"), summary["counts"]["revolutions"].get<size_t>())
      << Slurp(dir / "replay.log");
}

// graphs/mapping.yaml as on the robot, fed by the simulator served live: a stop (SIGINT)
// after the drive writes the map, the trajectory, the pose graph and the keyframes.
TEST(SimLive, TheMappingGraphBuildsAMapFromTheLiveSimulator) {
  const fs::path dir = fs::path(testing::TempDir()) / "navgraph_sim_live_mapping";
  fs::remove_all(dir);
  fs::create_directories(dir);
  RunGraphOnLiveSimulator(kMapping, dir, "9", {}, 1500);
  const fs::path out = dir / "live";
  for (const char* f :
       {"map/map.pcd", "trajectory.tum", "pose_graph.g2o", "keyframes/index.txt", "mapping.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f << "\n" << Slurp(dir / "graph.log");
  // ≈ 10 m driven: a keyframe every 2 m.
  const auto summary = nlohmann::json::parse(Slurp(out / "mapping.json"));
  EXPECT_GE(summary["keyframes"].get<int>(), 3) << summary.dump();
  EXPECT_GE(summary["icp_edges"].get<int>(), summary["keyframes"].get<int>() - 2);
  EXPECT_GT(summary["map"]["voxels"].get<size_t>(), 20000u);
}

TEST(SimInProcess, DriversSimFeedsAGraphAndRecordsItsGroundTruth) {
  const fs::path dir = fs::path(testing::TempDir()) / "navgraph_sim_inprocess";
  fs::remove_all(dir);
  const std::string graph = NAVGRAPH_SOURCE_DIR "/graphs/sim_inprocess.yaml";
  ASSERT_EQ(Wait(Spawn({"run", graph, "--out", (dir / "a").string(), "--set", "duration=2", "--set",
                        "every=1", "-q"},
                       dir.string() + "_a.log")),
            0)
      << Slurp(dir.string() + "_a.log");
  // Every whole revolution (2 s: the first and the last are partial), each with its
  // ground truth recorded beside it.
  ASSERT_TRUE(fs::is_regular_file(dir / "a" / "sim.mcap"));
  log::McapReader reader(dir / "a" / "sim.mcap");
  uint64_t labels = 0;
  reader.ReadMessages({}, [&](const log::MessageView& m) {
    labels += m.channel->topic == "/sim/labels";
    return true;
  });
  EXPECT_EQ(labels, 18u);
  EXPECT_EQ(Files(dir / "a" / "obstacles"), labels);
  // A replay source: the same run again gives the same log, byte for byte.
  ASSERT_EQ(Wait(Spawn({"run", graph, "--out", (dir / "b").string(), "--set", "duration=2", "--set",
                        "every=1", "-q"},
                       dir.string() + "_b.log")),
            0);
  EXPECT_TRUE(Slurp(dir / "a" / "sim.mcap") == Slurp(dir / "b" / "sim.mcap"));
}

}  // namespace
}  // namespace navgraph::sim
