// velodyne.pcap_source: HDL-32E packets replayed from a pcap or pcapng capture. The
// reader is drivers/net's PcapReader, which knows nothing of the engine.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "navgraph/engine/registry.hpp"
#include "net/pcap_file.hpp"
#include "velodyne/packet_source_nodes.hpp"
#include "velodyne/register.hpp"

namespace navgraph::velodyne {
namespace {

using engine::Between;

struct PcapSourceConfig {
  std::string file;
  int port = 2368;    // destination port filter; 0 = every UDP datagram
  double rate = 0.0;  // 0: as fast as possible; k: k x real time by the record stamps
  bool loop = false;  // start over at the end of the file
};

const engine::ConfigBinder<PcapSourceConfig>& Binder() {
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

// Port indices: the order of the outputs RegisterPcapSourceNode declares.
constexpr int kOutPackets = 0;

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
    out.Emit(kOutPackets, ToRawPacket(std::move(d), stamp, seq_++));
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

}  // namespace

void RegisterPcapSourceNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "velodyne.pcap_source";
  t.summary = "HDL-32E packets replayed from a pcap/pcapng capture";
  t.description =
      "Emits the UDP payload of every datagram to `port`, byte for byte, stamped with the "
      "record time (tcpdump, Wireshark, VeloView captures). A replay source: it never "
      "drops. A truncated file is replayed up to its last whole record, then fails with "
      "the byte offset.";
  t.outputs = {engine::Port<msgs::RawPacket>("packets", "One UDP payload per record")};
  t.params = Binder().specs();
  t.source_mode = engine::SourceMode::kReplay;
  t.check = [](const engine::ParamValues& v) -> std::string {
    const PcapSourceConfig c = Binder().Build(v);
    if (!std::filesystem::is_regular_file(c.file)) return "file '" + c.file + "' does not exist";
    return "";
  };
  t.make_source = [](const engine::ParamValues& v) {
    return std::make_unique<PcapSource>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::velodyne
