// velodyne.udp_source: HDL-32E packets live from a UDP socket. The socket is drivers/net's
// UdpReceiver, which knows nothing of the engine.

#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "navgraph/engine/registry.hpp"
#include "net/pcap_file.hpp"
#include "net/udp_socket.hpp"
#include "velodyne/packet_source_nodes.hpp"
#include "velodyne/register.hpp"

namespace navgraph::velodyne {
namespace {

using engine::AtLeast;
using engine::Between;

struct UdpSourceConfig {
  std::string url = "udp://0.0.0.0:2368";
  int receive_buffer = 8 << 20;  // SO_RCVBUF [bytes]
  double idle_timeout_s = 0.0;   // end after this long without a datagram; 0 = never
  int64_t max_packets = 0;       // end after this many datagrams; 0 = never
};

const engine::ConfigBinder<UdpSourceConfig>& Binder() {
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

// Port indices: the order of the outputs RegisterUdpSourceNode declares.
constexpr int kOutPackets = 0;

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
    out.Emit(kOutPackets, ToRawPacket(std::move(u), d.receive_time_ns, seq_++));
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

}  // namespace

void RegisterUdpSourceNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "velodyne.udp_source";
  t.summary = "HDL-32E packets live from a UDP socket";
  t.description =
      "Binds udp://ADDR:PORT (SO_REUSEADDR) and emits every datagram's payload stamped "
      "with the host receive time (CLOCK_REALTIME). A live source: when the graph falls "
      "behind, the oldest packets are dropped and counted. Oversized datagrams (> 2048 "
      "bytes) are dropped and reported at close.";
  t.outputs = {engine::Port<msgs::RawPacket>("packets", "One UDP payload per datagram")};
  t.params = Binder().specs();
  t.source_mode = engine::SourceMode::kLive;
  t.check = [](const engine::ParamValues& v) -> std::string {
    try {
      net::ParseUdpUrl(Binder().Build(v).url);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  t.make_source = [](const engine::ParamValues& v) {
    return std::make_unique<UdpSource>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::velodyne
