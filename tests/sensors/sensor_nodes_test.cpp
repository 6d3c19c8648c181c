// The gnss.*, odometry.* and imu.* source nodes in running graphs: from log files, and
// live over loopback (a TCP server the tcp:// source connects to, a UDP sender to a
// udp:// source, a client of a tcp-listen:// source). What arrives live must equal what
// the file-based read of the same lines gives.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "loopback.hpp"
#include "navgraph/engine/graph_spec.hpp"
#include "navgraph/engine/registry.hpp"
#include "navgraph/engine/runtime.hpp"
#include "nmea/register.hpp"
#include "odometry/register.hpp"

namespace navgraph {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;

// Everything a sink of type T received, shared with the test.
template <class T>
struct Received {
  std::mutex mu;
  std::vector<T> messages;
  size_t size() {
    std::lock_guard lock(mu);
    return messages.size();
  }
  std::vector<T> Take() {
    std::lock_guard lock(mu);
    return messages;
  }
};

template <class T>
void AddSink(engine::Registry& registry, const std::string& kind,
             std::shared_ptr<Received<T>> store) {
  struct Sink : engine::Node {
    explicit Sink(std::shared_ptr<Received<T>> s) : store(std::move(s)) {}
    void Process(engine::ProcessContext& ctx) override {
      std::lock_guard lock(store->mu);
      store->messages.push_back(*ctx.Input<T>(0));
    }
    std::shared_ptr<Received<T>> store;
  };
  engine::NodeType t;
  t.kind = kind;
  t.summary = "records what it receives";
  t.inputs = {engine::Port<T>("in", "")};
  t.make_node = [store](const engine::ParamValues&) { return std::make_unique<Sink>(store); };
  registry.Add(std::move(t));
}

class SensorNodesTest : public ::testing::Test {
 protected:
  SensorNodesTest() {
    nmea::RegisterGnssNodes(registry_);
    odometry::RegisterOdometryNodes(registry_);
    AddSink(registry_, "test.fix_sink", fixes_);
    AddSink(registry_, "test.odom_sink", odoms_);
    AddSink(registry_, "test.imu_sink", imus_);
  }
  ~SensorNodesTest() override {
    for (const auto& f : files_) std::filesystem::remove(f);
  }

  std::string WriteFile(const std::string& name, const std::string& content) {
    const auto path = std::filesystem::temp_directory_path() /
                      ("navgraph_" + std::to_string(::getpid()) + "_" + name);
    std::ofstream(path, std::ios::binary) << content;
    files_.push_back(path);
    return path.string();
  }

  engine::LoadResult Load(const std::string& yaml) {
    return engine::LoadGraphString(yaml, "test.yaml", registry_);
  }

  // A graph of one source of `kind` and the matching sink, with a queue deep enough
  // that a live source never drops in these short runs.
  engine::GraphSpec Graph(const std::string& kind, const std::string& url, const std::string& port,
                          const std::string& sink, const std::string& extra_params = "") {
    const std::string yaml = "nodes:\n  src: {type: " + kind + ", params: {url: '" + url + "'" +
                             extra_params + "}}\n  sink: {type: " + sink +
                             "}\nedges:\n  - {from: src." + port + ", to: sink.in, queue: 10000}\n";
    engine::LoadResult r = Load(yaml);
    std::string errors;
    for (const auto& d : r.errors) errors += d.ToString() + "\n";
    EXPECT_TRUE(r.ok()) << errors;
    return r.graph;
  }

  // Runs a graph whose source never ends until `done` holds (bounded), then stops it.
  engine::RunReport RunUntil(const engine::GraphSpec& g, const std::function<bool()>& done) {
    engine::Runtime runtime(g, {});
    engine::RunReport report;
    std::thread run([&] { report = runtime.Run(); });
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    while (!done() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(10ms);
    }
    runtime.RequestStop();
    run.join();
    return report;
  }

  engine::RunReport RunToEnd(const engine::GraphSpec& g) {
    engine::Runtime runtime(g, {});
    return runtime.Run();
  }

  engine::Registry registry_;
  std::shared_ptr<Received<msgs::GnssFix>> fixes_ = std::make_shared<Received<msgs::GnssFix>>();
  std::shared_ptr<Received<msgs::WheelOdometry>> odoms_ =
      std::make_shared<Received<msgs::WheelOdometry>>();
  std::shared_ptr<Received<msgs::Imu>> imus_ = std::make_shared<Received<msgs::Imu>>();
  std::vector<std::filesystem::path> files_;
};

// Three epochs, RMC before GGA (so every fix has a date), with a GSV to skip, a line
// with a bad checksum and an overlong line that must be counted, not stop the graph.
const std::vector<std::string> kNmeaLines = {
    "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A",
    "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47",
    "$GPGSV,3,1,11,03,03,111,00,04,15,270,00,06,01,010,00,13,06,292,00*74",
    "$GPRMC,092750.000,A,5321.6802,N,00630.3372,W,0.02,31.66,280511,,,A*43",
    "$GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,*76",
    "$GPGGA,092751.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,*00",
    "$GPRMC,092751.000,A,5321.6802,N,00630.3372,W,0.02,31.66,280511,,,A*42",
    "$GPGGA,092751.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,*77",
    "$GPGGA," + std::string(5000, '9'),  // overlong: dropped by the stream, counted
};

std::string Joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\r\n";
  return s;
}

bool SameDouble(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

void ExpectSameFixes(const std::vector<msgs::GnssFix>& a, const std::vector<msgs::GnssFix>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("fix " + std::to_string(i));
    EXPECT_EQ(a[i].header.stamp_ns, b[i].header.stamp_ns);
    EXPECT_EQ(a[i].header.seq, b[i].header.seq);
    EXPECT_EQ(a[i].header.frame_id, b[i].header.frame_id);
    EXPECT_TRUE(SameDouble(a[i].latitude, b[i].latitude));
    EXPECT_TRUE(SameDouble(a[i].longitude, b[i].longitude));
    EXPECT_TRUE(SameDouble(a[i].altitude, b[i].altitude));
    EXPECT_TRUE(SameDouble(a[i].hdop, b[i].hdop));
    EXPECT_EQ(a[i].satellites, b[i].satellites);
    EXPECT_EQ(a[i].status, b[i].status);
    EXPECT_EQ(a[i].has_velocity, b[i].has_velocity);
    EXPECT_TRUE(SameDouble(a[i].speed, b[i].speed));
    EXPECT_TRUE(SameDouble(a[i].course, b[i].course));
  }
}

TEST_F(SensorNodesTest, NmeaFileReplayDecodesAndReportsBadLinesByFileAndLine) {
  const std::string path = WriteFile("gnss.nmea", Joined(kNmeaLines));
  ::testing::internal::CaptureStderr();
  const engine::RunReport r =
      RunToEnd(Graph("gnss.nmea_file_source", path, "fix", "test.fix_sink"));
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(r.ok);
  const auto fixes = fixes_->Take();
  ASSERT_EQ(fixes.size(), 3u);
  // Epoch 1 from its RMC alone (the first sentence), epochs 2 and 3 merged.
  EXPECT_EQ(fixes[0].header.stamp_ns, (8847LL * 86400 + 12 * 3600 + 35 * 60 + 19) * 1'000'000'000);
  EXPECT_TRUE(std::isnan(fixes[0].altitude));
  EXPECT_NEAR(fixes[1].altitude, 61.7 + 55.2, 1e-9);
  EXPECT_TRUE(fixes[1].has_velocity);
  EXPECT_EQ(fixes[2].header.stamp_ns - fixes[1].header.stamp_ns, 1'000'000'000);
  EXPECT_THAT(err, HasSubstr(path + ":6: bad checksum"));
  EXPECT_THAT(err, HasSubstr("GSV=1"));
  EXPECT_THAT(err, HasSubstr("1 overlong (first at line 9)"));
}

TEST_F(SensorNodesTest, NmeaFilePacedByStampsDeliversTheSame) {
  // The 2011 epochs only (1 s apart; the 1994 one would be 17 years before them).
  const std::vector<std::string> lines(kNmeaLines.begin() + 3, kNmeaLines.end());
  const std::string path = WriteFile("gnss2011.nmea", Joined(lines));
  RunToEnd(Graph("gnss.nmea_file_source", path, "fix", "test.fix_sink"));
  const auto fast = fixes_->Take();
  fixes_->messages.clear();
  // The live kind also reads files; at 1000x the 1 s between epochs is 1 ms.
  RunToEnd(Graph("gnss.nmea_source", path, "fix", "test.fix_sink", ", pace: 1000"));
  ASSERT_EQ(fast.size(), 2u);
  ExpectSameFixes(fixes_->Take(), fast);
}

TEST_F(SensorNodesTest, NmeaOverTcpEqualsTheFileRead) {
  RunToEnd(Graph("gnss.nmea_file_source", WriteFile("gnss.nmea", Joined(kNmeaLines)), "fix",
                 "test.fix_sink"));
  const auto from_file = fixes_->Take();
  fixes_->messages.clear();

  testing::TcpServer server;
  std::thread peer([&] {
    const int fd = server.Accept();
    ASSERT_GE(fd, 0);
    // In pieces that split lines, as a TCP stream may.
    const std::string all = Joined(kNmeaLines);
    for (size_t i = 0; i < all.size(); i += 37) testing::SendAll(fd, all.substr(i, 37));
    // Hold the connection until the graph stops (it then closes its end).
    char c;
    ::recv(fd, &c, 1, 0);
    ::close(fd);
  });
  const engine::RunReport r =
      RunUntil(Graph("gnss.nmea_source", "tcp://127.0.0.1:" + std::to_string(server.port()), "fix",
                     "test.fix_sink"),
               [&] { return fixes_->size() >= from_file.size(); });
  peer.join();
  EXPECT_TRUE(r.ok);
  ExpectSameFixes(fixes_->Take(), from_file);
}

TEST_F(SensorNodesTest, NmeaOverUdpEqualsTheFileRead) {
  RunToEnd(Graph("gnss.nmea_file_source", WriteFile("gnss.nmea", Joined(kNmeaLines)), "fix",
                 "test.fix_sink"));
  const auto from_file = fixes_->Take();
  fixes_->messages.clear();

  const uint16_t port = testing::FreeUdpPort();
  const engine::GraphSpec g =
      Graph("gnss.nmea_source", "udp://127.0.0.1:" + std::to_string(port), "fix", "test.fix_sink");
  std::thread sender([&] {
    testing::UdpSender udp(port);
    ASSERT_TRUE(udp.WaitForReceiver());
    // One epoch per datagram (RMC and GGA together), as receivers that batch do; the
    // first datagram holds one line only.
    udp.Send(kNmeaLines[0] + "\r\n");
    for (size_t i = 1; i < kNmeaLines.size(); i += 2) {
      std::string d = kNmeaLines[i] + "\r\n";
      if (i + 1 < kNmeaLines.size()) d += kNmeaLines[i + 1] + "\r\n";
      udp.Send(d);
    }
  });
  const engine::RunReport r = RunUntil(g, [&] { return fixes_->size() >= from_file.size(); });
  sender.join();
  EXPECT_TRUE(r.ok);
  ExpectSameFixes(fixes_->Take(), from_file);
}

const std::vector<std::string> kOdomLines = {
    "$ODOM,1000000,4294967196,0",  // 100 ticks below a 32-bit wrap
    "$ODOM,1020000,4,4096*00",     // bad checksum: counted, skipped
    "$ODOM,1020000,4,4096",       "$ODOM,1040000,104,8192",
    "$ODOM,1030000,110,8200",  // time going backwards
    "$ODOM,1060000,204,12288",
};

TEST_F(SensorNodesTest, WheelOdometryOverUdpEqualsTheFileRead) {
  const std::string params = ", ticks_per_revolution: 4096, wheel_radius_left: 0.2";
  ::testing::internal::CaptureStderr();
  RunToEnd(Graph("odometry.wheel_file_source", WriteFile("odom.log", Joined(kOdomLines)), "odom",
                 "test.odom_sink", params));
  const std::string err = ::testing::internal::GetCapturedStderr();
  const auto from_file = odoms_->Take();
  ASSERT_EQ(from_file.size(), 4u);
  EXPECT_EQ(from_file[1].left_ticks, 4294967196LL + 104);  // unwrapped, not 4
  EXPECT_NEAR(from_file[1].left_speed, 104.0 / 4096 * 2 * M_PI * 0.2 / 0.02, 1e-9);
  EXPECT_THAT(err, HasSubstr(":2: bad checksum"));
  EXPECT_THAT(err, HasSubstr(":5: stamp 1030000 us is not after 1040000 us"));
  odoms_->messages.clear();

  const uint16_t port = testing::FreeUdpPort();
  const engine::GraphSpec g =
      Graph("odometry.wheel_source", "udp://127.0.0.1:" + std::to_string(port), "odom",
            "test.odom_sink", params);
  std::thread sender([&] {
    testing::UdpSender udp(port);
    ASSERT_TRUE(udp.WaitForReceiver());
    for (const auto& l : kOdomLines) udp.Send(l);  // one line per datagram, no newline
  });
  const engine::RunReport r = RunUntil(g, [&] { return odoms_->size() >= from_file.size(); });
  sender.join();
  EXPECT_TRUE(r.ok);
  const auto live = odoms_->Take();
  ASSERT_EQ(live.size(), from_file.size());
  for (size_t i = 0; i < live.size(); ++i) {
    EXPECT_EQ(live[i].header.stamp_ns, from_file[i].header.stamp_ns);
    EXPECT_EQ(live[i].left_ticks, from_file[i].left_ticks);
    EXPECT_EQ(live[i].right_ticks, from_file[i].right_ticks);
    EXPECT_EQ(live[i].left_speed, from_file[i].left_speed);
    EXPECT_EQ(live[i].right_speed, from_file[i].right_speed);
  }
}

TEST_F(SensorNodesTest, ImuOverTcpListenEqualsTheFileRead) {
  const std::vector<std::string> lines = {"$GYRO,100,0.25", "$IMU,200,0.1,0.2,0.3,0,0,9.81",
                                          "$IMU,300,0,0,0.1,0,0,9.8,0,0,0,1", "$ODOM,350,1,1",
                                          "$GYRO,400,-0.25*03"};
  RunToEnd(Graph("imu.file_source", WriteFile("imu.log", Joined(lines)), "imu", "test.imu_sink"));
  const auto from_file = imus_->Take();
  ASSERT_EQ(from_file.size(), 4u);
  imus_->messages.clear();

  // The node listens; the test connects as the sensor would. The port is found by
  // binding port 0 first and releasing it.
  uint16_t port = 0;
  {
    testing::TcpServer probe;
    port = probe.port();
  }
  const engine::GraphSpec g =
      Graph("imu.source", "tcp-listen://127.0.0.1:" + std::to_string(port), "imu", "test.imu_sink");
  std::thread client([&] {
    const int fd = testing::ConnectTcp(port);
    ASSERT_GE(fd, 0);
    testing::SendAll(fd, Joined(lines));
    ::close(fd);
  });
  const engine::RunReport r = RunUntil(g, [&] { return imus_->size() >= from_file.size(); });
  client.join();
  EXPECT_TRUE(r.ok);
  const auto live = imus_->Take();
  ASSERT_EQ(live.size(), from_file.size());
  for (size_t i = 0; i < live.size(); ++i) {
    EXPECT_EQ(live[i].header.stamp_ns, from_file[i].header.stamp_ns);
    EXPECT_EQ(live[i].angular_velocity, from_file[i].angular_velocity);
    EXPECT_EQ(live[i].linear_acceleration, from_file[i].linear_acceleration);
    EXPECT_EQ(live[i].has_orientation, from_file[i].has_orientation);
  }
}

TEST_F(SensorNodesTest, ValidationRejectsBadUrlsAndSocketsForFileKinds) {
  const auto errors = [&](const std::string& yaml) {
    std::string all;
    for (const auto& d : Load(yaml).errors) all += d.ToString() + "\n";
    return all;
  };
  EXPECT_THAT(errors("nodes:\n  g: {type: gnss.nmea_source, params: {url: 'tcp://host'}}\n"),
              HasSubstr("missing ':PORT'"));
  EXPECT_THAT(
      errors("nodes:\n  g: {type: gnss.nmea_file_source, params: {url: 'udp://0.0.0.0:5'}}\n"),
      HasSubstr("reads files only"));
  EXPECT_THAT(errors("nodes:\n  w: {type: odometry.wheel_source, params: {url: 'a.log', "
                     "counter_bits: 1}}\n"),
              HasSubstr("counter_bits"));
  EXPECT_THAT(errors("nodes:\n  i: {type: imu.file_source, params: {url: 'tcp://h:1'}}\n"),
              HasSubstr("use imu.source"));
}

TEST_F(SensorNodesTest, MissingLogFileFailsToOpenNamingIt) {
  const engine::RunReport r =
      RunToEnd(Graph("gnss.nmea_file_source", "/nonexistent/x.nmea", "fix", "test.fix_sink"));
  EXPECT_FALSE(r.ok);
  ASSERT_FALSE(r.errors.empty());
  EXPECT_THAT(r.errors[0].what, HasSubstr("/nonexistent/x.nmea"));
  EXPECT_EQ(r.errors[0].phase, "open");
}

}  // namespace
}  // namespace navgraph
