// The velodyne.* nodes in running graphs: pcap replay -> decoder, the same capture sent
// live over loopback UDP (same revolutions), a truncated capture, the pcap recorder, and
// parameter validation.

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <iterator>
#include <mutex>
#include <thread>

#include "navgraph/engine/graph_spec.hpp"
#include "navgraph/engine/runtime.hpp"
#include "net/pcap_file.hpp"
#include "net/udp_socket.hpp"
#include "packet_builder.hpp"
#include "velodyne/hdl32e.hpp"
#include "velodyne/register.hpp"

namespace navgraph::velodyne {
namespace {

using ::testing::HasSubstr;
using testing::kCapture;
using testing::TempPath;

// What test.collect saw.
struct Collected {
  std::mutex mu;
  std::vector<std::shared_ptr<const msgs::PointCloud>> clouds;
};

class VelodyneNodesTest : public ::testing::Test {
 protected:
  VelodyneNodesTest() {
    RegisterVelodyneNodes(registry_);
    engine::NodeType t;
    t.kind = "test.collect";
    t.summary = "keeps every cloud";
    t.inputs = {engine::Port<msgs::PointCloud>("cloud", "")};
    struct Collect : engine::Node {
      explicit Collect(std::shared_ptr<Collected> c) : out(std::move(c)) {}
      void Process(engine::ProcessContext& ctx) override {
        std::lock_guard lock(out->mu);
        out->clouds.push_back(ctx.Input<msgs::PointCloud>(0));
      }
      std::shared_ptr<Collected> out;
    };
    t.make_node = [c = collected_](const engine::ParamValues&) {
      return std::make_unique<Collect>(c);
    };
    registry_.Add(std::move(t));
  }

  engine::LoadResult Load(const std::string& yaml, std::map<std::string, std::string> vars = {}) {
    return engine::LoadGraphString(yaml, "test.yaml", registry_, {.vars = std::move(vars)});
  }

  engine::RunReport Run(const std::string& yaml, std::map<std::string, std::string> vars = {},
                        std::function<void()> alongside = nullptr) {
    const engine::LoadResult loaded = Load(yaml, std::move(vars));
    std::string errors;
    for (const auto& d : loaded.errors) errors += d.ToString() + "\n";
    EXPECT_TRUE(loaded.ok()) << errors;
    engine::RunOptions options;
    options.threads = 2;
    engine::Runtime runtime(loaded.graph, options);
    std::thread side;
    if (alongside) side = std::thread(alongside);
    engine::RunReport report = runtime.Run();
    if (side.joinable()) side.join();
    return report;
  }

  std::vector<std::shared_ptr<const msgs::PointCloud>> Clouds() {
    std::lock_guard lock(collected_->mu);
    return collected_->clouds;
  }

  engine::Registry registry_;
  std::shared_ptr<Collected> collected_ = std::make_shared<Collected>();
};

const char* kReplayGraph = R"(
nodes:
  src:
    type: velodyne.pcap_source
    params:
      file: ${file}
      rate: ${rate}
  dec: {type: velodyne.decoder}
  sink: {type: test.collect}
edges: [src.packets -> dec.packets, dec.cloud -> sink.cloud]
)";

// The library's answer for the same packets, to compare graphs with.
std::vector<Revolution> LibraryRevolutions(size_t packets = SIZE_MAX) {
  const auto datagrams = net::ReadUdpDatagrams(kCapture, {.destination_port = 2368});
  RevolutionAssembler assembler({}, {});
  std::vector<Revolution> out;
  for (size_t i = 0; i < std::min(packets, datagrams.size()); ++i) {
    assembler.Add(datagrams[i].payload, datagrams[i].stamp_ns, &out);
  }
  return out;
}

void ExpectSameCloud(const msgs::PointCloud& a, const msgs::PointCloud& b) {
  ASSERT_EQ(a.points.size(), b.points.size());
  for (size_t i = 0; i < a.points.size(); ++i) {
    const msgs::Point &p = a.points[i], &q = b.points[i];
    ASSERT_TRUE(p.x == q.x && p.y == q.y && p.z == q.z && p.time == q.time &&
                p.intensity == q.intensity && p.ring == q.ring)
        << "point " << i;
  }
}

TEST_F(VelodyneNodesTest, PcapReplayGivesTheLibrarysRevolutions) {
  for (const char* rate : {"0", "50"}) {  // as fast as possible, and paced at 50x
    collected_->clouds.clear();
    const engine::RunReport r = Run(kReplayGraph, {{"file", kCapture}, {"rate", rate}});
    ASSERT_TRUE(r.ok);
    const auto clouds = Clouds();
    const auto expected = LibraryRevolutions();
    ASSERT_EQ(clouds.size(), 2u);
    ASSERT_EQ(expected.size(), 2u);
    for (size_t k = 0; k < clouds.size(); ++k) {
      EXPECT_EQ(clouds[k]->header.stamp_ns, expected[k].cloud.header.stamp_ns);
      EXPECT_EQ(clouds[k]->header.frame_id, "velodyne");
      ExpectSameCloud(*clouds[k], expected[k].cloud);
    }
  }
}

TEST_F(VelodyneNodesTest, TruncatedCaptureKeepsWhatCameBeforeAndNamesTheByte) {
  const auto datagrams = net::ReadUdpDatagrams(kCapture);
  std::ifstream in(kCapture, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const uint64_t cut_record = 495;
  const uint64_t offset = datagrams[cut_record].file_offset;
  const std::string path = TempPath("cut495.pcap");
  std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<long>(offset + 100));

  const engine::RunReport r = Run(kReplayGraph, {{"file", path}, {"rate", "0"}});
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].node, "src");
  EXPECT_THAT(r.errors[0].what, HasSubstr(path + ": truncated at byte " + std::to_string(offset)));
  const auto expected = LibraryRevolutions(cut_record);
  const auto clouds = Clouds();
  ASSERT_EQ(clouds.size(), expected.size());
  ASSERT_GE(clouds.size(), 2u);
  for (size_t k = 0; k < clouds.size(); ++k) ExpectSameCloud(*clouds[k], expected[k].cloud);
}

TEST_F(VelodyneNodesTest, PcapSinkRecordsThePacketsByteForByte) {
  const std::string out = TempPath("recorded.pcap");
  const engine::RunReport r = Run(R"(
nodes:
  src: {type: velodyne.pcap_source, params: {file: "${file}"}}
  rec: {type: velodyne.pcap_sink, params: {file: "${out}"}}
edges: [src.packets -> rec.packets]
)",
                                  {{"file", kCapture}, {"out", out}});
  ASSERT_TRUE(r.ok);
  const auto original = net::ReadUdpDatagrams(kCapture);
  const auto recorded = net::ReadUdpDatagrams(out);
  ASSERT_EQ(recorded.size(), original.size());
  for (size_t i = 0; i < recorded.size(); ++i) {
    EXPECT_EQ(recorded[i].payload, original[i].payload);
    EXPECT_EQ(recorded[i].stamp_ns, original[i].stamp_ns);  // the capture has µs stamps
    EXPECT_EQ(recorded[i].source_port, original[i].source_port);
    EXPECT_EQ(recorded[i].destination_port, 2368);
  }
}

// A port no one uses now: bind port 0, read it back, close. The graph binds it again.
uint16_t FreeUdpPort() {
  net::UdpReceiver probe({.bind = {"127.0.0.1", 0}});
  return probe.port();
}

// True once someone holds 127.0.0.1:port (our probe, without SO_REUSEADDR, cannot bind).
bool PortTaken(uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool taken =
      ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 && errno == EADDRINUSE;
  ::close(fd);
  return taken;
}

// The capture sent over loopback to velodyne.udp_source gives the very revolutions the
// pcap replay gives: the decoder sees the same bytes, only the receive stamps differ
// (they pick the hour; point times are relative to the revolution).
TEST_F(VelodyneNodesTest, LiveLoopbackGivesTheSameRevolutionsAsTheReplay) {
  const uint16_t port = FreeUdpPort();
  const auto datagrams = net::ReadUdpDatagrams(kCapture, {.destination_port = 2368});
  auto send = [&] {
    for (int i = 0; i < 500 && !PortTaken(port); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    net::UdpSender sender({"127.0.0.1", port});
    for (size_t i = 0; i < datagrams.size(); ++i) {
      sender.Send(datagrams[i].payload);
      // Paced at ≈ 4x the sensor's rate, so that the socket buffer never overflows.
      std::this_thread::sleep_for(std::chrono::microseconds(150));
    }
  };
  const engine::RunReport r = Run(R"(
nodes:
  src:
    type: velodyne.udp_source
    params:
      url: udp://127.0.0.1:${port}
      receive_buffer: 16777216
      idle_timeout_s: 1.5
      max_packets: 500
  dec: {type: velodyne.decoder}
  sink: {type: test.collect}
edges:
  - {from: src.packets, to: dec.packets, queue: 1024}
  - dec.cloud -> sink.cloud
)",
                                  {{"port", std::to_string(port)}}, send);
  ASSERT_TRUE(r.ok);
  for (const auto& n : r.stats.nodes) EXPECT_EQ(n.drops, 0u) << n.name;
  const auto clouds = Clouds();
  const auto expected = LibraryRevolutions();
  ASSERT_EQ(clouds.size(), expected.size());
  for (size_t k = 0; k < clouds.size(); ++k) ExpectSameCloud(*clouds[k], expected[k].cloud);
}

// loop: the file is replayed again and again until the graph is stopped. The packets'
// own clocks repeat, so every pass gives the same revolutions (same sensor stamps).
TEST_F(VelodyneNodesTest, LoopReplaysUntilStopped) {
  const engine::LoadResult loaded = Load(R"(
nodes:
  src:
    type: velodyne.pcap_source
    params:
      file: ${file}
      loop: true
  dec: {type: velodyne.decoder}
  sink: {type: test.collect}
edges: [src.packets -> dec.packets, dec.cloud -> sink.cloud]
)",
                                         {{"file", kCapture}});
  ASSERT_TRUE(loaded.ok());
  engine::RunOptions options;
  options.threads = 2;
  engine::Runtime runtime(loaded.graph, options);
  std::thread stopper([&] {
    for (int i = 0; i < 3000 && Clouds().size() < 6; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    runtime.RequestStop();
  });
  const engine::RunReport r = runtime.Run();
  stopper.join();
  EXPECT_TRUE(r.ok);
  const auto clouds = Clouds();
  ASSERT_GE(clouds.size(), 6u);
  const auto expected = LibraryRevolutions();
  ASSERT_EQ(expected.size(), 2u);
  for (size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(clouds[k]->header.stamp_ns, expected[k % 2].cloud.header.stamp_ns) << k;
    ExpectSameCloud(*clouds[k], expected[k % 2].cloud);
  }
}

TEST_F(VelodyneNodesTest, ValidationNamesBadParameters) {
  struct Case {
    std::string yaml;
    std::string error;
  };
  const std::vector<Case> cases = {
      {"nodes: {s: {type: velodyne.udp_source, params: {url: 'udp://host:1'}}}",
       "bad UDP URL 'udp://host:1'"},
      {"nodes: {s: {type: velodyne.pcap_source, params: {file: /nonexistent.pcap}}}",
       "file '/nonexistent.pcap' does not exist"},
      {"nodes:\n  s: {type: velodyne.pcap_source, params: {file: " + std::string(kCapture) +
           "}}\n  d: {type: velodyne.decoder, params: {calibration: /nonexistent/db.xml}}\n"
           "edges: [s.packets -> d.packets]\n",
       "/nonexistent/db.xml: cannot open"},
      {"nodes:\n  s: {type: velodyne.pcap_source, params: {file: " + std::string(kCapture) +
           "}}\n  d: {type: velodyne.decoder, params: {min_range: 5, max_range: 2}}\n"
           "edges: [s.packets -> d.packets]\n",
       "max_range = 2. Violated constraint: max_range > min_range"},
  };
  for (const Case& c : cases) {
    const engine::LoadResult r = Load(c.yaml);
    std::string errors;
    for (const auto& d : r.errors) errors += d.ToString() + "\n";
    EXPECT_THAT(errors, HasSubstr(c.error)) << c.yaml;
  }
}

TEST_F(VelodyneNodesTest, DecoderUsesACalibrationFile) {
  collected_->clouds.clear();
  const engine::RunReport r = Run(R"(
nodes:
  src: {type: velodyne.pcap_source, params: {file: "${file}"}}
  dec: {type: velodyne.decoder, params: {calibration: "${cal}", frame_id: lidar, min_range: 2.0}}
  sink: {type: test.collect}
edges: [src.packets -> dec.packets, dec.cloud -> sink.cloud]
)",
                                  {{"file", kCapture}, {"cal", testing::kCalibrationXml}});
  ASSERT_TRUE(r.ok);
  const auto clouds = Clouds();
  ASSERT_EQ(clouds.size(), 2u);
  const auto expected = LibraryRevolutions();
  EXPECT_EQ(clouds[0]->header.frame_id, "lidar");
  EXPECT_LT(clouds[0]->points.size(), expected[0].cloud.points.size());  // gated at 2 m
  for (const auto& p : clouds[0]->points)
    ASSERT_GE(std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z), 2.f - 1e-4f);
}

}  // namespace
}  // namespace navgraph::velodyne
