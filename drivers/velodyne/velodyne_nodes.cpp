// Node adapters of the HDL-32E driver: packets from a pcap file (replay) or a UDP
// socket (live), the decoder that turns them into revolutions, and a pcap recorder.
// The work is in drivers/net and velodyne/hdl32e.cpp, which know nothing of the engine.

#include <arpa/inet.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include "navgraph/engine/registry.hpp"
#include "net/pcap_file.hpp"
#include "net/udp_socket.hpp"
#include "velodyne/calibration.hpp"
#include "velodyne/hdl32e.hpp"
#include "velodyne/register.hpp"

namespace navgraph::velodyne {
namespace {

using engine::AtLeast;
using engine::Between;

std::shared_ptr<msgs::RawPacket> ToRawPacket(net::UdpDatagram&& d, int64_t stamp_ns, uint64_t seq) {
  auto packet = std::make_shared<msgs::RawPacket>();
  packet->header.stamp_ns = stamp_ns;
  packet->header.seq = seq;
  packet->data = std::move(d.payload);
  packet->source_address = d.source_address;
  packet->source_port = d.source_port;
  packet->destination_port = d.destination_port;
  return packet;
}

// ---- velodyne.pcap_source --------------------------------------------------------------

struct PcapSourceConfig {
  std::string file;
  int port = 2368;    // destination port filter; 0 = every UDP datagram
  double rate = 0.0;  // 0: as fast as possible; k: k x real time by the record stamps
  bool loop = false;  // start over at the end of the file
};

const engine::ConfigBinder<PcapSourceConfig>& PcapSourceBinder() {
  static const engine::ConfigBinder<PcapSourceConfig> binder = [] {
    engine::ConfigBinder<PcapSourceConfig> b;
    b.Required("file", &PcapSourceConfig::file, "Capture file (pcap or pcapng)")
        .Param("port", &PcapSourceConfig::port, "",
               "UDP destination port to replay (HDL-32E data: 2368); 0 = every port",
               Between(0, 65535))
        .Param("rate", &PcapSourceConfig::rate, "x",
               "Playback speed relative to the record stamps; 0 = as fast as possible",
               Between(0.0, 1000.0))
        .Param("loop", &PcapSourceConfig::loop, "",
               "Start over at the end of the file (record stamps keep increasing; the "
               "packets' own sensor stamps repeat)");
    return b;
  }();
  return binder;
}

// Replay: never drops; the engine holds it back while the graph is busy. A file cut
// short is replayed up to its last whole record, then the poll fails with the reader's
// "FILE: truncated at byte N" message.
class PcapSource : public engine::SourceNode {
 public:
  explicit PcapSource(PcapSourceConfig c) : config_(std::move(c)) {}

  void Open() override { Reopen(); }

  engine::PollResult Poll(engine::Emitter& out, const std::stop_token& stop) override {
    if (ended_) return engine::PollResult::kEnd;
    net::UdpDatagram d;
    while (!reader_->Next(&d)) {
      if (!reader_->error().empty()) {
        ended_ = true;
        throw std::runtime_error(reader_->error());
      }
      if (!config_.loop || last_stamp_ns_ < 0) {  // a file without a datagram never loops
        ended_ = true;
        return engine::PollResult::kEnd;
      }
      loop_offset_ns_ += last_stamp_ns_ - first_stamp_ns_ + 1'000'000;
      Reopen();
    }
    if (first_stamp_ns_ < 0) first_stamp_ns_ = d.stamp_ns;
    last_stamp_ns_ = d.stamp_ns;
    const int64_t stamp = d.stamp_ns + loop_offset_ns_;
    if (config_.rate > 0) Pace(stamp, stop);
    out.Emit(0, ToRawPacket(std::move(d), stamp, seq_++));
    return engine::PollResult::kMore;
  }

  // Says what the file held besides the replayed datagrams (first pass), so that a
  // capture on the wrong port or with fragments is not silently empty.
  void Close() override {
    if (!reader_) return;  // Open failed
    const net::PcapStats& s = first_pass_stats_ ? *first_pass_stats_ : reader_->stats();
    if (s.datagrams == s.records) return;
    std::fprintf(
        stderr,
        "[velodyne.pcap_source] %s: %llu records, %llu datagrams replayed; skipped: "
        "%llu other port, %llu non-IPv4, %llu non-UDP, %llu fragments, %llu "
        "truncated, %llu malformed\n",
        config_.file.c_str(), static_cast<unsigned long long>(s.records),
        static_cast<unsigned long long>(s.datagrams), static_cast<unsigned long long>(s.other_port),
        static_cast<unsigned long long>(s.non_ipv4), static_cast<unsigned long long>(s.non_udp),
        static_cast<unsigned long long>(s.fragments),
        static_cast<unsigned long long>(s.truncated_records),
        static_cast<unsigned long long>(s.malformed));
  }

 private:
  void Reopen() {
    if (reader_ && !first_pass_stats_) first_pass_stats_ = reader_->stats();
    net::PcapReaderConfig rc;
    rc.destination_port = static_cast<uint16_t>(config_.port);
    reader_ = std::make_unique<net::PcapReader>(config_.file, rc);
  }

  // Waits until the wall clock reaches the stamp scaled by rate, polling stop.
  void Pace(int64_t stamp_ns, const std::stop_token& stop) {
    using Clock = std::chrono::steady_clock;
    if (!paced_) {
      paced_ = true;
      start_ = Clock::now();
      pace_origin_ns_ = stamp_ns;
    }
    const auto due =
        start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                     (stamp_ns - pace_origin_ns_) * 1e-9 / config_.rate));
    while (!stop.stop_requested() && Clock::now() < due) {
      std::this_thread::sleep_for(
          std::min<Clock::duration>(due - Clock::now(), std::chrono::milliseconds(20)));
    }
  }

  PcapSourceConfig config_;
  std::unique_ptr<net::PcapReader> reader_;
  std::optional<net::PcapStats> first_pass_stats_;
  bool ended_ = false;
  uint64_t seq_ = 0;
  int64_t first_stamp_ns_ = -1, last_stamp_ns_ = -1, loop_offset_ns_ = 0;
  bool paced_ = false;
  std::chrono::steady_clock::time_point start_;
  int64_t pace_origin_ns_ = 0;
};

// ---- velodyne.udp_source ---------------------------------------------------------------

struct UdpSourceConfig {
  std::string url = "udp://0.0.0.0:2368";
  int receive_buffer = 8 << 20;  // SO_RCVBUF [bytes]
  double idle_timeout_s = 0.0;   // end after this long without a datagram; 0 = never
  int64_t max_packets = 0;       // end after this many datagrams; 0 = never
};

const engine::ConfigBinder<UdpSourceConfig>& UdpSourceBinder() {
  static const engine::ConfigBinder<UdpSourceConfig> binder = [] {
    engine::ConfigBinder<UdpSourceConfig> b;
    b.Param("url", &UdpSourceConfig::url, "", "Where to listen: udp://ADDR:PORT")
        .Param("receive_buffer", &UdpSourceConfig::receive_buffer, "bytes",
               "Socket receive buffer (SO_RCVBUF; capped by net.core.rmem_max)",
               Between(0, 1 << 30))
        .Param("idle_timeout_s", &UdpSourceConfig::idle_timeout_s, "s",
               "End the stream after this long without a datagram; 0 = run until stopped",
               Between(0.0, 86400.0))
        .Param("max_packets", &UdpSourceConfig::max_packets, "",
               "End the stream after this many datagrams; 0 = no limit", AtLeast(0));
    return b;
  }();
  return binder;
}

// Live: the engine keeps the newest packets and counts drops when the graph falls
// behind. Polls with a short timeout so that a stop is prompt.
class UdpSource : public engine::SourceNode {
 public:
  explicit UdpSource(UdpSourceConfig c) : config_(std::move(c)) {}

  void Open() override {
    net::UdpReceiverConfig rc;
    rc.bind = net::ParseUdpUrl(config_.url);
    rc.receive_buffer_bytes = config_.receive_buffer;
    receiver_ = std::make_unique<net::UdpReceiver>(rc);
    last_datagram_ = std::chrono::steady_clock::now();
  }

  engine::PollResult Poll(engine::Emitter& out, const std::stop_token&) override {
    net::ReceivedDatagram d;
    const auto now = std::chrono::steady_clock::now();
    if (!receiver_->Receive(std::chrono::milliseconds(50), &d)) {
      const bool idle =
          config_.idle_timeout_s > 0 &&
          now - last_datagram_ > std::chrono::duration<double>(config_.idle_timeout_s);
      return idle ? engine::PollResult::kEnd : engine::PollResult::kMore;
    }
    last_datagram_ = now;
    if (d.truncated) {  // cut by the receive buffer: not the datagram the sensor sent
      ++oversized_;
      return engine::PollResult::kMore;
    }
    net::UdpDatagram u;
    u.payload = std::move(d.payload);
    u.source_address = d.source_address;
    u.source_port = d.source_port;
    u.destination_port = receiver_->port();
    out.Emit(0, ToRawPacket(std::move(u), d.receive_time_ns, seq_++));
    const bool done = config_.max_packets > 0 && static_cast<int64_t>(seq_) >= config_.max_packets;
    return done ? engine::PollResult::kEnd : engine::PollResult::kMore;
  }

  void Close() override {
    if (oversized_ > 0) {
      std::fprintf(stderr, "[velodyne.udp_source] %s: dropped %llu oversized datagrams\n",
                   config_.url.c_str(), static_cast<unsigned long long>(oversized_));
    }
  }

 private:
  UdpSourceConfig config_;
  std::unique_ptr<net::UdpReceiver> receiver_;
  std::chrono::steady_clock::time_point last_datagram_;
  uint64_t seq_ = 0;
  uint64_t oversized_ = 0;
};

// ---- velodyne.decoder ------------------------------------------------------------------

struct DecoderNodeConfig {
  std::string calibration;  // "" = built-in table
  double min_range = DecoderConfig{}.min_range;
  double max_range = DecoderConfig{}.max_range;
  double cut_azimuth = AssemblerConfig{}.cut_azimuth_deg;
  std::string frame_id = AssemblerConfig{}.frame_id;
  bool emit_partial = AssemblerConfig{}.emit_partial;
  double max_gap_s = AssemblerConfig{}.max_gap_s;
  DualReturns dual_returns = DecoderConfig{}.dual_returns;
  bool accept_unset_factory_bytes = DecoderConfig{}.accept_unset_factory_bytes;

  DecoderConfig Decoder() const {
    DecoderConfig d;
    d.min_range = min_range;
    d.max_range = max_range;
    d.dual_returns = dual_returns;
    d.accept_unset_factory_bytes = accept_unset_factory_bytes;
    return d;
  }
  AssemblerConfig Assembler() const {
    AssemblerConfig a;
    a.cut_azimuth_deg = cut_azimuth;
    a.emit_partial = emit_partial;
    a.max_gap_s = max_gap_s;
    a.frame_id = frame_id;
    return a;
  }
};

const engine::ConfigBinder<DecoderNodeConfig>& DecoderBinder() {
  static const engine::ConfigBinder<DecoderNodeConfig> binder = [] {
    engine::ConfigBinder<DecoderNodeConfig> b;
    b.Param("calibration", &DecoderNodeConfig::calibration, "",
            "Laser table: a Velodyne db.xml or ROS velodyne_pointcloud .yaml; \"\" = the "
            "built-in HDL-32E table")
        .Param("min_range", &DecoderNodeConfig::min_range, "m",
               "Returns nearer than this are dropped (the vehicle itself)", Between(0.0, 200.0))
        .Param("max_range", &DecoderNodeConfig::max_range, "m",
               "Returns farther than this are dropped", Between(0.0, 200.0))
        .Param("cut_azimuth", &DecoderNodeConfig::cut_azimuth, "deg",
               "A revolution ends where the azimuth crosses this angle (0 = straight ahead)",
               Between(0.0, 359.99))
        .Param("frame_id", &DecoderNodeConfig::frame_id, "", "Frame id of the clouds")
        .Param("emit_partial", &DecoderNodeConfig::emit_partial, "",
               "Also emit partial revolutions (the first, the last, around gaps); they carry "
               "no marker in the cloud, so leave false unless partial turns are wanted")
        .Param("max_gap_s", &DecoderNodeConfig::max_gap_s, "s",
               "A pause longer than this between packets ends the revolution as partial",
               Between(1e-4, 3600.0))
        .Choice("dual_returns", &DecoderNodeConfig::dual_returns,
                {{"both", DualReturns::kBoth},
                 {"strongest", DualReturns::kStrongest},
                 {"last", DualReturns::kLast}},
                "Dual-return packets (0x39): which returns become points")
        .Param("accept_unset_factory_bytes", &DecoderNodeConfig::accept_unset_factory_bytes, "",
               "Decode packets whose factory bytes are 0 (early firmware) as HDL-32E");
    return b;
  }();
  return binder;
}

// Serial: the assembler keeps the revolution in progress. Malformed and foreign
// packets are counted, never thrown: one bad datagram must not stop a robot's LIDAR.
class DecoderNode : public engine::Node {
 public:
  explicit DecoderNode(const DecoderNodeConfig& c)
      : assembler_(c.Assembler(), c.Decoder(), LoadCalibration(c.calibration)) {}

  void Process(engine::ProcessContext& ctx) override {
    const auto packet = ctx.Input<msgs::RawPacket>(0);
    done_.clear();
    assembler_.Add(packet->data, packet->header.stamp_ns, &done_);
    for (Revolution& r : done_) {
      ctx.Emit(0, std::make_shared<msgs::PointCloud>(std::move(r.cloud)));
    }
  }

  void Close(engine::Emitter& out) override {
    if (auto r = assembler_.Flush())
      out.Emit(0, std::make_shared<msgs::PointCloud>(std::move(r->cloud)));
    const DecoderStats& s = assembler_.stats();
    if (s.bad_size + s.foreign_model + s.bad_return_mode + s.bad_blocks + s.time_backwards +
            s.time_gaps >
        0) {
      std::fprintf(stderr, "[velodyne.decoder] warning: %s\n", s.ToString().c_str());
    }
  }

 private:
  RevolutionAssembler assembler_;
  std::vector<Revolution> done_;
};

// ---- velodyne.pcap_sink -----------------------------------------------------------------

struct PcapSinkConfig {
  std::string file;
  bool nanosecond = false;
  std::string destination_address = "255.255.255.255";  // the HDL-32E broadcasts
};

const engine::ConfigBinder<PcapSinkConfig>& PcapSinkBinder() {
  static const engine::ConfigBinder<PcapSinkConfig> binder = [] {
    engine::ConfigBinder<PcapSinkConfig> b;
    b.Required("file", &PcapSinkConfig::file, "Capture file to write (classic pcap, Ethernet)")
        .Param("nanosecond", &PcapSinkConfig::nanosecond, "",
               "Nanosecond record stamps (magic a1b23c4d) instead of microseconds")
        .Param("destination_address", &PcapSinkConfig::destination_address, "",
               "IPv4 destination written into each record");
    return b;
  }();
  return binder;
}

// Serial: it owns a file. Records are whole after every Process; Close flushes.
class PcapSink : public engine::Node {
 public:
  explicit PcapSink(PcapSinkConfig c) : config_(std::move(c)) {}

  void Open() override {
    if (inet_pton(AF_INET, config_.destination_address.c_str(), &destination_) != 1) {
      throw std::runtime_error("destination_address '" + config_.destination_address +
                               "' is not a dotted IPv4 address");
    }
    const auto parent = std::filesystem::path(config_.file).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    net::PcapWriterConfig wc;
    wc.nanosecond = config_.nanosecond;
    writer_ = std::make_unique<net::PcapWriter>(config_.file, wc);
  }

  void Process(engine::ProcessContext& ctx) override {
    const auto packet = ctx.Input<msgs::RawPacket>(0);
    net::UdpDatagram d;
    d.stamp_ns = packet->header.stamp_ns;
    d.source_address = packet->source_address;
    d.destination_address = ntohl(destination_.s_addr);
    d.source_port = packet->source_port;
    d.destination_port = packet->destination_port != 0 ? packet->destination_port : 2368;
    d.payload = packet->data;
    writer_->Write(d);
  }

  void Close(engine::Emitter&) override {
    if (writer_) writer_->Close();
  }

 private:
  PcapSinkConfig config_;
  in_addr destination_{};
  std::unique_ptr<net::PcapWriter> writer_;
};

}  // namespace

void RegisterVelodyneNodes(engine::Registry& registry) {
  {
    engine::NodeType t;
    t.kind = "velodyne.pcap_source";
    t.summary = "HDL-32E packets replayed from a pcap/pcapng capture";
    t.description =
        "Emits the UDP payload of every datagram to `port`, byte for byte, stamped with the "
        "record time (tcpdump, Wireshark, VeloView captures). A replay source: it never "
        "drops. A truncated file is replayed up to its last whole record, then fails with "
        "the byte offset.";
    t.outputs = {engine::Port<msgs::RawPacket>("packets", "One UDP payload per record")};
    t.params = PcapSourceBinder().specs();
    t.source_mode = engine::SourceMode::kReplay;
    t.check = [](const engine::ParamValues& v) -> std::string {
      const PcapSourceConfig c = PcapSourceBinder().Build(v);
      if (!std::filesystem::is_regular_file(c.file)) return "file '" + c.file + "' does not exist";
      return "";
    };
    t.make_source = [](const engine::ParamValues& v) {
      return std::make_unique<PcapSource>(PcapSourceBinder().Build(v));
    };
    registry.Add(std::move(t));
  }
  {
    engine::NodeType t;
    t.kind = "velodyne.udp_source";
    t.summary = "HDL-32E packets live from a UDP socket";
    t.description =
        "Binds udp://ADDR:PORT (SO_REUSEADDR) and emits every datagram's payload stamped "
        "with the host receive time (CLOCK_REALTIME). A live source: when the graph falls "
        "behind, the oldest packets are dropped and counted. Oversized datagrams (> 2048 "
        "bytes) are dropped and reported at close.";
    t.outputs = {engine::Port<msgs::RawPacket>("packets", "One UDP payload per datagram")};
    t.params = UdpSourceBinder().specs();
    t.source_mode = engine::SourceMode::kLive;
    t.check = [](const engine::ParamValues& v) -> std::string {
      try {
        net::ParseUdpUrl(UdpSourceBinder().Build(v).url);
      } catch (const std::exception& e) {
        return e.what();
      }
      return "";
    };
    t.make_source = [](const engine::ParamValues& v) {
      return std::make_unique<UdpSource>(UdpSourceBinder().Build(v));
    };
    registry.Add(std::move(t));
  }
  {
    engine::NodeType t;
    t.kind = "velodyne.decoder";
    t.summary = "HDL-32E packets to point clouds, one per revolution";
    t.description =
        "Decodes 1206-byte HDL-32E data packets (User's Manual App. B) with a laser table, "
        "gates ranges, and cuts a revolution where the azimuth crosses cut_azimuth. Points "
        "are in the sensor frame (x forward, y left, z up), ring 0 = lowest laser, time = "
        "firing time after the cloud's stamp (its first firing, sensor time). Partial "
        "revolutions are dropped unless emit_partial. Wrong-size, foreign-model and "
        "bad-flag packets are counted and reported at close, never thrown.";
    t.inputs = {engine::Port<msgs::RawPacket>("packets", "HDL-32E data packets")};
    t.outputs = {engine::Port<msgs::PointCloud>("cloud", "One cloud per revolution")};
    t.params = DecoderBinder().specs();
    t.check = [](const engine::ParamValues& v) -> std::string {
      const DecoderNodeConfig c = DecoderBinder().Build(v);
      std::string e = Validate(c.Decoder());
      const std::string a = Validate(c.Assembler());
      if (!a.empty()) e += (e.empty() ? "" : "\n") + a;
      if (!e.empty()) return e;
      try {
        LoadCalibration(c.calibration);
      } catch (const std::exception& ex) {
        return ex.what();
      }
      return "";
    };
    t.make_node = [](const engine::ParamValues& v) {
      return std::make_unique<DecoderNode>(DecoderBinder().Build(v));
    };
    registry.Add(std::move(t));
  }
  {
    engine::NodeType t;
    t.kind = "velodyne.pcap_sink";
    t.summary = "Records raw packets into a pcap file (Ethernet/IPv4/UDP)";
    t.description =
        "Writes each RawPacket as one record stamped with its header stamp, so that "
        "tcpdump, Wireshark and velodyne.pcap_source read it back. The file is valid "
        "after every record.";
    t.inputs = {engine::Port<msgs::RawPacket>("packets", "Packets to record")};
    t.params = PcapSinkBinder().specs();
    t.make_node = [](const engine::ParamValues& v) {
      return std::make_unique<PcapSink>(PcapSinkBinder().Build(v));
    };
    registry.Add(std::move(t));
  }
}

}  // namespace navgraph::velodyne
