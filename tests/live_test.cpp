// The same engine live and on logs, end to end through the binary: a graph of the
// robot's four sensor drivers runs live while this test plays the sensors over
// loopback (the real HDL-32E capture to a UDP port, wheel odometry and gyro lines over
// UDP, NMEA from a TCP server the GNSS driver connects to). Stopped with SIGINT, it
// leaves a complete log of everything the sensors sent and the decoded revolutions;
// replaying the log through the same graph writes the same revolutions.

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "navgraph/log/mcap.hpp"
#include "net/pcap_file.hpp"
#include "net/udp_socket.hpp"
#include "nmea/sentence.hpp"
#include "support/process.hpp"

namespace navgraph {
namespace {

namespace fs = std::filesystem;

constexpr const char* kGraph = R"(
navgraph: 1
nodes:
  lidar: {type: velodyne.udp_source, params: {url: "${lidar_url}", receive_buffer: 8388608}}
  odom: {type: odometry.wheel_source, params: {url: "${odom_url}"}}
  gyro: {type: imu.source, params: {url: "${gyro_url}"}}
  gnss: {type: gnss.nmea_source, params: {url: "${gnss_url}"}}
  decoder: {type: velodyne.decoder, params: {min_range: 1.0}}
  clouds: {type: io.cloud_sink, params: {path: "${out}/clouds"}}
edges:
  - {from: lidar.packets, to: decoder.packets, queue: 512}
  - decoder.cloud -> clouds.cloud
record:
  file: "${out}/sensors.mcap"
)";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A port the kernel has free now (bound to 0, read back, released).
using testing_support::FreePort;
using testing_support::Spawn;
using testing_support::Wait;

std::string Nmea(const std::string& body) {
  char sum[8];
  std::snprintf(sum, sizeof sum, "*%02X", nmea::Checksum(body));
  return "$" + body + sum + "\r\n";
}

TEST(LiveTest, FourDriversLiveThenReplayedGiveTheSameRevolutions) {
  const fs::path dir = fs::path(::testing::TempDir()) / "navgraph_live_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "graph.yaml") << kGraph;
  const auto packets = net::ReadUdpDatagrams(
      (fs::path(NAVGRAPH_DATA_DIR) / "hdl32e/sample_velodyne_hdl32.pcap").string());
  ASSERT_EQ(packets.size(), 500u);

  // The GNSS receiver: a TCP server the driver connects to.
  const int server = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(server, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(listen(server, 1), 0);
  socklen_t len = sizeof addr;
  getsockname(server, reinterpret_cast<sockaddr*>(&addr), &len);
  const uint16_t lidar = FreePort(SOCK_DGRAM), odom = FreePort(SOCK_DGRAM),
                 gyro = FreePort(SOCK_DGRAM);
  auto url = [](uint16_t port) { return "udp://127.0.0.1:" + std::to_string(port); };

  const fs::path live = dir / "live";
  const pid_t pid = Spawn({"run", (dir / "graph.yaml").string(), "--out", live.string(), "--set",
                           "lidar_url=" + url(lidar), "--set", "odom_url=" + url(odom), "--set",
                           "gyro_url=" + url(gyro), "--set",
                           "gnss_url=tcp://127.0.0.1:" + std::to_string(ntohs(addr.sin_port))},
                          dir / "live.log");
  // Every node is open (the UDP sockets bound) once a source polls: wait for the GNSS
  // driver to connect.
  pollfd pfd{server, POLLIN, 0};
  ASSERT_EQ(poll(&pfd, 1, 20000), 1)
      << "the GNSS driver did not connect: " << Slurp(dir / "live.log");
  const int gnss = accept(server, nullptr, nullptr);
  ASSERT_GE(gnss, 0);

  net::UdpSender lidar_out({"127.0.0.1", lidar}), odom_out({"127.0.0.1", odom}),
      gyro_out({"127.0.0.1", gyro});
  int lines = 0, fixes = 0;
  for (size_t i = 0; i < packets.size(); ++i) {
    lidar_out.Send(packets[i].payload);
    if (i % 10 == 0) {  // odometry and gyro at 1/10 of the packet rate
      const std::string stamp = std::to_string(1'000'000 + i * 553);
      const std::string o =
          "$ODOM," + stamp + "," + std::to_string(i * 3) + "," + std::to_string(i * 3 + 1) + "\n";
      const std::string g = "$GYRO," + stamp + ",0.0125\n";
      odom_out.Send({reinterpret_cast<const uint8_t*>(o.data()), o.size()});
      gyro_out.Send({reinterpret_cast<const uint8_t*>(g.data()), g.size()});
      ++lines;
    }
    if (i % 100 == 0) {  // a GGA+RMC epoch
      char t[32];
      std::snprintf(t, sizeof t, "1235%02d.00", fixes);
      const std::string epoch =
          Nmea(std::string("GPGGA,") + t + ",4344.3051,N,00725.4765,E,1,09,0.9,55.0,M,46.9,M,,") +
          Nmea(std::string("GPRMC,") + t + ",A,4344.3051,N,00725.4765,E,0.5,84.4,131226,,,A");
      ASSERT_EQ(send(gnss, epoch.data(), epoch.size(), 0), static_cast<ssize_t>(epoch.size()));
      ++fixes;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(150));
  }
  // Let the last datagrams through, then stop the run as a user would.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(pid, SIGINT);
  EXPECT_EQ(Wait(pid), 130) << Slurp(dir / "live.log");
  close(gnss);
  close(server);

  log::McapReader reader(live / "sensors.mcap");
  EXPECT_TRUE(reader.complete()) << "the log must be complete after SIGINT";
  std::map<std::string, uint64_t> counts;
  for (const auto& [id, c] : reader.channels())
    counts[c.topic] = reader.statistics().channel_message_counts.at(id);
  EXPECT_EQ(counts["/lidar/packets"], 500u);
  EXPECT_EQ(counts["/odom/odom"], static_cast<uint64_t>(lines));
  EXPECT_EQ(counts["/gyro/imu"], static_cast<uint64_t>(lines));
  // The last epoch waited for a successor that never came; the driver's Flush at the
  // stop sent it.
  EXPECT_EQ(counts["/gnss/fix"], static_cast<uint64_t>(fixes));

  // A live source drops its oldest packets when the graph falls behind (the log keeps
  // them all): the comparison below needs a run without drops.
  {
    std::istringstream table(Slurp(dir / "live.log"));
    std::string line, name, kind, calls, errors, drops;
    bool found = false;
    while (std::getline(table, line)) {
      std::istringstream row(line);
      if (row >> name >> kind >> calls >> errors >> drops && name == "lidar") {
        found = true;
        EXPECT_EQ(drops, "0") << "the live run dropped packets:\n" << Slurp(dir / "live.log");
      }
    }
    EXPECT_TRUE(found) << Slurp(dir / "live.log");
  }

  // Replayed through the very same graph: every driver becomes a player.
  const fs::path replay = dir / "replay";
  const pid_t again =
      Spawn({"run", (dir / "graph.yaml").string(), "--out", replay.string(), "-q", "--replay",
             (live / "sensors.mcap").string(), "--fast", "--set", "lidar_url=udp://127.0.0.1:9",
             "--set", "odom_url=udp://127.0.0.1:9", "--set", "gyro_url=udp://127.0.0.1:9", "--set",
             "gnss_url=tcp://127.0.0.1:9"},
            dir / "replay.log");
  ASSERT_EQ(Wait(again), 0) << Slurp(dir / "replay.log");
  int compared = 0;
  for (const auto& f : fs::directory_iterator(live / "clouds")) {
    EXPECT_TRUE(Slurp(f.path()) == Slurp(replay / "clouds" / f.path().filename()))
        << f.path().filename() << " differs between the live run and its replay";
    ++compared;
  }
  EXPECT_EQ(compared, 2);  // the capture's two whole revolutions
}

}  // namespace
}  // namespace navgraph
