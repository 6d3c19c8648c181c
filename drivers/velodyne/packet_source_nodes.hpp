#pragma once

// Adapter support: what velodyne.pcap_source and velodyne.udp_source share (not API, and
// no driver includes it).

#include <cstdint>
#include <memory>
#include <utility>

#include "navgraph/msgs/messages.hpp"
#include "net/pcap_file.hpp"

namespace navgraph::velodyne {

// The message of one datagram: its payload byte for byte, its addresses, the given stamp
// and sequence number.
inline std::shared_ptr<msgs::RawPacket> ToRawPacket(net::UdpDatagram&& d, int64_t stamp_ns,
                                                    uint64_t seq) {
  auto packet = std::make_shared<msgs::RawPacket>();
  packet->header.stamp_ns = stamp_ns;
  packet->header.seq = seq;
  packet->data = std::move(d.payload);
  packet->source_address = d.source_address;
  packet->source_port = d.source_port;
  packet->destination_port = d.destination_port;
  return packet;
}

}  // namespace navgraph::velodyne
