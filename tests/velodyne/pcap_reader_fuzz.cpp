// Fuzz target: the pcap reader on an arbitrary capture held in memory (libpcap reads it
// through fmemopen). It must return datagrams or an error, never crash, and its
// counters must account for every record.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <stdexcept>

#include "net/pcap_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using navgraph::net::PcapReader;
  try {
    PcapReader reader(std::span<const uint8_t>(data, size), "fuzz.pcap", {});
    navgraph::net::UdpDatagram d;
    while (reader.Next(&d)) {
      if (d.payload.size() > 65535) std::abort();
    }
    const auto& s = reader.stats();
    if (s.datagrams + s.other_port + s.non_ipv4 + s.non_udp + s.fragments + s.truncated_records +
            s.malformed !=
        s.records) {
      std::abort();
    }
  } catch (const std::runtime_error&) {
    // A rejected file (magic, header, link type): the expected answer to most inputs.
  }
  return 0;
}
