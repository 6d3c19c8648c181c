// velodyne.pcap_sink: raw packets recorded into a pcap file (Ethernet/IPv4/UDP) by
// drivers/net's PcapWriter, which knows nothing of the engine.

#include <arpa/inet.h>

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "navgraph/engine/registry.hpp"
#include "net/pcap_file.hpp"
#include "velodyne/register.hpp"

namespace navgraph::velodyne {
namespace {

struct PcapSinkConfig {
  std::string file;
  bool nanosecond = false;
  std::string destination_address = "255.255.255.255";  // the HDL-32E broadcasts
};

const engine::ConfigBinder<PcapSinkConfig>& Binder() {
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

// Port indices: the order of the inputs RegisterPcapSinkNode declares.
constexpr int kInPackets = 0;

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
    const auto packet = ctx.Input<msgs::RawPacket>(kInPackets);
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

void RegisterPcapSinkNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "velodyne.pcap_sink";
  t.summary = "Records raw packets into a pcap file (Ethernet/IPv4/UDP)";
  t.description =
      "Writes each RawPacket as one record stamped with its header stamp, so that "
      "tcpdump, Wireshark and velodyne.pcap_source read it back. The file is valid "
      "after every record.";
  t.inputs = {engine::Port<msgs::RawPacket>("packets", "Packets to record")};
  t.params = Binder().specs();
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<PcapSink>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::velodyne
