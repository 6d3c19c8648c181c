#pragma once

// UDP datagrams from and to capture files (tcpdump, Wireshark, VeloView). The reader
// uses libpcap, so it reads classic pcap (µs and ns) and pcapng; libpcap stays inside
// pcap_file.cpp. The writer writes classic pcap by hand: Ethernet/IPv4/UDP records that
// tcpdump and tshark read back.
//
// Only what a sensor driver needs is decoded: link layer (Ethernet with 802.1Q/802.1ad
// tags, Linux cooked SLL and SLL2, raw IPv4, BSD loopback), IPv4, UDP. Everything else
// is skipped and counted. IP fragments are counted and skipped, NOT reassembled: the
// Velodyne's 1206-byte payloads never fragment on a 1500-byte MTU, so a fragment means
// the capture holds traffic this reader does not serve.

#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace navgraph::net {

// One UDP datagram as it was captured.
struct UdpDatagram {
  int64_t stamp_ns = 0;              // record time [ns since the Unix epoch]
  uint32_t source_address = 0;       // IPv4, host byte order
  uint32_t destination_address = 0;  // IPv4, host byte order
  uint16_t source_port = 0;
  uint16_t destination_port = 0;
  std::vector<uint8_t> payload;  // the UDP payload, byte for byte
  uint64_t record_index = 0;     // 0-based index of the record in the file
  uint64_t file_offset = 0;      // byte offset of the record header (classic pcap only)
};

struct PcapReaderConfig {
  // Only datagrams to this UDP port are returned; 0 = every port. The HDL-32E sends
  // data to 2368 and position (GPS) packets to 8308.
  uint16_t destination_port = 0;
};

// What the reader saw. Every record lands in exactly one of the counters below records.
struct PcapStats {
  uint64_t records = 0;            // records read from the file
  uint64_t datagrams = 0;          // UDP datagrams returned
  uint64_t other_port = 0;         // UDP to a port the filter excludes
  uint64_t non_ipv4 = 0;           // ARP, IPv6, LLDP, ... (skipped)
  uint64_t non_udp = 0;            // IPv4 but TCP, ICMP, ... (skipped)
  uint64_t fragments = 0;          // IPv4 fragments (skipped, not reassembled)
  uint64_t truncated_records = 0;  // caplen < len cut the datagram (skipped)
  uint64_t malformed = 0;          // bad IPv4/UDP header or length (skipped)
};

// Reads a capture file record by record. Thread-compatible.
//
// Errors: the constructor throws std::runtime_error naming the file for a missing file,
// a wrong magic number, a truncated global header or an unsupported link type. A file
// cut inside a record is not an exception: Next returns false after the last complete
// record and error() says "FILE: truncated at byte N ...", so that everything good
// before is kept.
class PcapReader {
 public:
  explicit PcapReader(const std::string& path, PcapReaderConfig config = {});
  // A capture held in memory (fuzzing, tests); `name` stands for the file in messages.
  PcapReader(std::span<const uint8_t> bytes, const std::string& name, PcapReaderConfig config = {});
  ~PcapReader();
  PcapReader(const PcapReader&) = delete;
  PcapReader& operator=(const PcapReader&) = delete;

  // The next UDP datagram that passes the filter; false at the end of the file or at
  // the first unreadable record (see error()).
  bool Next(UdpDatagram* out);

  // Empty, or why reading stopped before the end of the file.
  const std::string& error() const { return error_; }
  const PcapStats& stats() const { return stats_; }
  int link_type() const { return link_type_; }  // libpcap DLT_* value
  bool pcapng() const { return pcapng_; }
  const std::string& name() const { return name_; }

 private:
  void Open(FILE* file);
  // Classifies one record; true if it is a datagram that passes the filter.
  bool Parse(const uint8_t* frame, uint32_t caplen, uint32_t len, UdpDatagram* out);

  std::string name_;
  PcapReaderConfig config_;
  std::vector<uint8_t> memory_;  // the capture, when read from memory
  struct Handle;
  std::unique_ptr<Handle> handle_;
  int link_type_ = 0;
  bool pcapng_ = false;
  uint64_t offset_ = 0;  // byte offset of the next record header (classic pcap)
  bool done_ = false;
  std::string error_;
  PcapStats stats_;
};

// Reads every datagram of a file into memory. Throws std::runtime_error for what the
// constructor rejects and for a truncated file (the message of error()).
std::vector<UdpDatagram> ReadUdpDatagrams(const std::string& path, PcapReaderConfig config = {},
                                          PcapStats* stats = nullptr);

struct PcapWriterConfig {
  bool nanosecond = false;  // magic a1b23c4d with ns stamps, else a1b2c3d4 with µs
  uint32_t snaplen = 65535;
};

// Writes classic pcap, link type Ethernet. Each datagram becomes one record: Ethernet
// (locally administered MACs), IPv4 (with a correct header checksum, DF set, TTL 64)
// and UDP (checksum 0 = not computed, which RFC 768 allows over IPv4).
// Thread-compatible. Throws std::runtime_error naming the file on I/O errors; the
// destructor flushes and closes.
class PcapWriter {
 public:
  explicit PcapWriter(const std::string& path, PcapWriterConfig config = {});
  ~PcapWriter();
  PcapWriter(const PcapWriter&) = delete;
  PcapWriter& operator=(const PcapWriter&) = delete;

  // Throws std::invalid_argument if the payload exceeds 65507 bytes (the IPv4 limit).
  void Write(const UdpDatagram& datagram);
  // A record of arbitrary link-layer bytes: `frame` is what is stored (caplen),
  // `original_length` the length on the wire (>= frame.size()).
  void WriteFrame(int64_t stamp_ns, std::span<const uint8_t> frame, uint32_t original_length);
  void Flush();
  void Close();
  uint64_t records() const { return records_; }

 private:
  std::string path_;
  PcapWriterConfig config_;
  FILE* file_ = nullptr;
  uint64_t records_ = 0;
  uint16_t ip_id_ = 0;
};

// The bytes of an Ethernet/IPv4/UDP frame carrying the datagram (what PcapWriter
// stores), for tests that craft odd records.
std::vector<uint8_t> EthernetUdpFrame(const UdpDatagram& datagram, uint16_t ip_id = 0);

// IPv4 header checksum (RFC 791) over `header`, with its checksum field as stored.
uint16_t Ipv4Checksum(std::span<const uint8_t> header);

}  // namespace navgraph::net
