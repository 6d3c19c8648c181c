#include "net/pcap_file.hpp"

#include <pcap/pcap.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace navgraph::net {
namespace {

constexpr uint32_t kMagicMicro = 0xa1b2c3d4;
constexpr uint32_t kMagicNano = 0xa1b23c4d;
constexpr uint32_t kMagicPcapng = 0x0a0d0d0a;  // section header block type, palindromic
constexpr uint64_t kGlobalHeaderSize = 24;
constexpr uint64_t kRecordHeaderSize = 16;

constexpr uint16_t kEtherIpv4 = 0x0800;
constexpr uint16_t kEtherVlan = 0x8100;     // 802.1Q
constexpr uint16_t kEtherQinQ = 0x88a8;     // 802.1ad
constexpr uint16_t kEtherQinQOld = 0x9100;  // pre-standard double tagging
constexpr uint8_t kIpProtoUdp = 17;

uint16_t Be16(const uint8_t* p) { return static_cast<uint16_t>(p[0] << 8 | p[1]); }
uint32_t Be32(const uint8_t* p) {
  return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | p[3];
}
uint32_t Le32(const uint8_t* p) {
  return uint32_t{p[3]} << 24 | uint32_t{p[2]} << 16 | uint32_t{p[1]} << 8 | p[0];
}
void PutBe16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v >> 8);
  p[1] = static_cast<uint8_t>(v);
}
void PutBe32(uint8_t* p, uint32_t v) {
  PutBe16(p, static_cast<uint16_t>(v >> 16));
  PutBe16(p + 2, static_cast<uint16_t>(v));
}

std::string Hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

// Checks the start of the file before libpcap sees it, so that the common mistakes get
// a message naming the byte: libpcap's own say neither file nor offset.
void CheckGlobalHeader(const uint8_t* head, size_t available, uint64_t file_size,
                       const std::string& name) {
  if (available < 4) {
    throw std::runtime_error(name + ": truncated at byte " + std::to_string(file_size) +
                             ": the file ends inside the 4-byte magic number");
  }
  const uint32_t le = Le32(head);
  const uint32_t be = Be32(head);
  const bool classic =
      le == kMagicMicro || be == kMagicMicro || le == kMagicNano || be == kMagicNano;
  if (!classic && le != kMagicPcapng) {
    throw std::runtime_error(name + ": wrong magic " + Hex32(be) +
                             " at byte 0: not a pcap or pcapng capture");
  }
  if (classic && file_size < kGlobalHeaderSize) {
    throw std::runtime_error(name + ": truncated at byte " + std::to_string(file_size) +
                             ": the file ends inside the 24-byte pcap global header");
  }
}

bool SupportedLinkType(int dlt) {
  switch (dlt) {
    case DLT_EN10MB:
    case DLT_LINUX_SLL:
    case DLT_LINUX_SLL2:
    case DLT_RAW:
    case DLT_IPV4:
    case DLT_NULL:
    case DLT_LOOP:
      return true;
    default:
      return false;
  }
}

}  // namespace

struct PcapReader::Handle {
  pcap_t* pcap = nullptr;
  ~Handle() {
    if (pcap != nullptr) pcap_close(pcap);
  }
};

PcapReader::PcapReader(const std::string& path, PcapReaderConfig config)
    : name_(path), config_(config), handle_(std::make_unique<Handle>()) {
  std::ifstream probe(path, std::ios::binary | std::ios::ate);
  if (!probe) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  const auto size = static_cast<uint64_t>(probe.tellg());
  probe.seekg(0);
  uint8_t head[4] = {};
  probe.read(reinterpret_cast<char*>(head), sizeof head);
  CheckGlobalHeader(head, static_cast<size_t>(probe.gcount()), size, name_);
  FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  Open(file);
}

PcapReader::PcapReader(std::span<const uint8_t> bytes, const std::string& name,
                       PcapReaderConfig config)
    : name_(name),
      config_(config),
      memory_(bytes.begin(), bytes.end()),
      handle_(std::make_unique<Handle>()) {
  CheckGlobalHeader(memory_.data(), memory_.size(), memory_.size(), name_);
  FILE* file = fmemopen(memory_.data(), memory_.size(), "rb");
  if (file == nullptr) throw std::runtime_error(name + ": fmemopen: " + std::strerror(errno));
  Open(file);
}

PcapReader::~PcapReader() = default;

void PcapReader::Open(FILE* file) {
  char errbuf[PCAP_ERRBUF_SIZE] = {};
  // On success the pcap_t owns `file` (pcap_close closes it); on failure it stays ours.
  // Nanosecond precision: libpcap scales µs files up, so one code path serves both.
  handle_->pcap =
      pcap_fopen_offline_with_tstamp_precision(file, PCAP_TSTAMP_PRECISION_NANO, errbuf);
  if (handle_->pcap == nullptr) {
    std::fclose(file);
    throw std::runtime_error(name_ + ": not a readable capture: " + errbuf);
  }
  link_type_ = pcap_datalink(handle_->pcap);
  pcapng_ = pcap_major_version(handle_->pcap) != 2;  // libpcap reports pcapng as 1.0
  if (!SupportedLinkType(link_type_)) {
    const char* dlt_name = pcap_datalink_val_to_name(link_type_);
    throw std::runtime_error(
        name_ + ": unsupported link type " + std::to_string(link_type_) + " (" +
        (dlt_name != nullptr ? dlt_name : "unknown") +
        "); supported: EN10MB (Ethernet), LINUX_SLL, LINUX_SLL2, RAW, IPV4, NULL, LOOP");
  }
  offset_ = kGlobalHeaderSize;
}

bool PcapReader::Next(UdpDatagram* out) {
  while (!done_) {
    pcap_pkthdr* header = nullptr;
    const u_char* frame = nullptr;
    const int r = pcap_next_ex(handle_->pcap, &header, &frame);
    if (r == PCAP_ERROR_BREAK) {  // -2: clean end of file
      done_ = true;
      break;
    }
    if (r != 1) {
      done_ = true;
      const std::string where = pcapng_ ? std::string("after record ") +
                                              std::to_string(stats_.records) +
                                              " (pcapng: byte offsets not tracked)"
                                        : "truncated at byte " + std::to_string(offset_);
      error_ = name_ + ": " + where + ": record " + std::to_string(stats_.records) +
               " is incomplete or corrupt (libpcap: " + pcap_geterr(handle_->pcap) + ")";
      break;
    }
    const uint64_t record_offset = offset_;
    const uint64_t index = stats_.records++;
    offset_ += kRecordHeaderSize + header->caplen;
    if (Parse(frame, header->caplen, header->len, out)) {
      out->stamp_ns = static_cast<int64_t>(header->ts.tv_sec) * 1'000'000'000 + header->ts.tv_usec;
      out->record_index = index;
      out->file_offset = pcapng_ ? 0 : record_offset;
      ++stats_.datagrams;
      return true;
    }
  }
  return false;
}

bool PcapReader::Parse(const uint8_t* frame, uint32_t caplen, uint32_t len, UdpDatagram* out) {
  // A header that runs past the captured bytes is a truncated record if the capture cut
  // the frame (caplen < len), else a malformed one.
  auto short_of = [&](size_t needed) {
    if (needed <= caplen) return false;
    ++(caplen < len ? stats_.truncated_records : stats_.malformed);
    return true;
  };
  size_t off = 0;
  uint16_t ethertype = kEtherIpv4;
  switch (link_type_) {
    case DLT_EN10MB:
      if (short_of(14)) return false;
      ethertype = Be16(frame + 12);
      off = 14;
      while (ethertype == kEtherVlan || ethertype == kEtherQinQ || ethertype == kEtherQinQOld) {
        if (short_of(off + 4)) return false;
        ethertype = Be16(frame + off + 2);
        off += 4;
      }
      break;
    case DLT_LINUX_SLL:  // 16-byte cooked header, protocol last
      if (short_of(16)) return false;
      ethertype = Be16(frame + 14);
      off = 16;
      break;
    case DLT_LINUX_SLL2:  // 20-byte cooked header, protocol first
      if (short_of(20)) return false;
      ethertype = Be16(frame);
      off = 20;
      break;
    case DLT_NULL:    // 4-byte address family in the capturing host's byte order
    case DLT_LOOP: {  // ... in network byte order
      if (short_of(4)) return false;
      const uint32_t family = Le32(frame);
      ethertype = (family == 2 || family == 0x02000000) ? kEtherIpv4 : 0;
      off = 4;
      break;
    }
    default:  // DLT_RAW, DLT_IPV4: the IP header comes first
      if (short_of(1)) return false;
      ethertype = (frame[0] >> 4) == 4 ? kEtherIpv4 : 0;
      break;
  }
  if (ethertype != kEtherIpv4) {
    ++stats_.non_ipv4;
    return false;
  }
  // IPv4 (RFC 791). The header checksum is not verified: capture files hold what the
  // NIC delivered, and offloading often leaves it unset in outgoing traffic.
  if (short_of(off + 20)) return false;
  const uint8_t* ip = frame + off;
  const size_t ihl = static_cast<size_t>(ip[0] & 0x0f) * 4;
  const size_t total = Be16(ip + 2);
  if ((ip[0] >> 4) != 4 || ihl < 20 || total < ihl) {
    ++stats_.malformed;
    return false;
  }
  const uint16_t fragment = Be16(ip + 6);
  if ((fragment & 0x2000) != 0 || (fragment & 0x1fff) != 0) {  // more fragments, or an offset
    ++stats_.fragments;
    return false;
  }
  if (ip[9] != kIpProtoUdp) {
    ++stats_.non_udp;
    return false;
  }
  if (off + total > len) {  // the IP datagram claims more than the frame held on the wire
    ++stats_.malformed;
    return false;
  }
  if (short_of(off + total)) return false;
  const uint8_t* udp = ip + ihl;
  if (total - ihl < 8) {
    ++stats_.malformed;
    return false;
  }
  const size_t udp_length = Be16(udp + 4);
  if (udp_length < 8 || udp_length > total - ihl) {
    ++stats_.malformed;
    return false;
  }
  const uint16_t destination_port = Be16(udp + 2);
  if (config_.destination_port != 0 && destination_port != config_.destination_port) {
    ++stats_.other_port;
    return false;
  }
  out->source_address = Be32(ip + 12);
  out->destination_address = Be32(ip + 16);
  out->source_port = Be16(udp);
  out->destination_port = destination_port;
  out->payload.assign(udp + 8, udp + udp_length);
  return true;
}

std::vector<UdpDatagram> ReadUdpDatagrams(const std::string& path, PcapReaderConfig config,
                                          PcapStats* stats) {
  PcapReader reader(path, config);
  std::vector<UdpDatagram> out;
  UdpDatagram d;
  while (reader.Next(&d)) out.push_back(std::move(d));
  if (stats != nullptr) *stats = reader.stats();
  if (!reader.error().empty()) throw std::runtime_error(reader.error());
  return out;
}

// ---- writer ---------------------------------------------------------------------------

uint16_t Ipv4Checksum(std::span<const uint8_t> header) {
  uint32_t sum = 0;
  for (size_t i = 0; i + 1 < header.size(); i += 2) sum += Be16(header.data() + i);
  if (header.size() % 2 != 0) sum += uint32_t{header.back()} << 8;
  while (sum > 0xffff) sum = (sum & 0xffff) + (sum >> 16);
  return static_cast<uint16_t>(~sum);
}

std::vector<uint8_t> EthernetUdpFrame(const UdpDatagram& d, uint16_t ip_id) {
  constexpr size_t kMaxPayload = 65535 - 20 - 8;
  if (d.payload.size() > kMaxPayload) {
    throw std::invalid_argument("UDP payload of " + std::to_string(d.payload.size()) +
                                " bytes exceeds the IPv4 limit of 65507");
  }
  std::vector<uint8_t> f(14 + 20 + 8 + d.payload.size(), 0);
  // Ethernet II: broadcast destination (the HDL-32E broadcasts), a locally
  // administered source MAC.
  std::memset(f.data(), 0xff, 6);
  const uint8_t source_mac[6] = {0x02, 0x00, 0x00, 0x00, 0x00, 0x01};
  std::memcpy(f.data() + 6, source_mac, 6);
  PutBe16(f.data() + 12, kEtherIpv4);
  uint8_t* ip = f.data() + 14;
  ip[0] = 0x45;  // version 4, 5 words
  PutBe16(ip + 2, static_cast<uint16_t>(20 + 8 + d.payload.size()));
  PutBe16(ip + 4, ip_id);
  PutBe16(ip + 6, 0x4000);  // don't fragment
  ip[8] = 64;               // TTL
  ip[9] = kIpProtoUdp;
  PutBe32(ip + 12, d.source_address);
  PutBe32(ip + 16, d.destination_address);
  PutBe16(ip + 10, Ipv4Checksum({ip, 20}));
  uint8_t* udp = ip + 20;
  PutBe16(udp, d.source_port);
  PutBe16(udp + 2, d.destination_port);
  PutBe16(udp + 4, static_cast<uint16_t>(8 + d.payload.size()));
  // udp + 6: checksum 0 = "not computed" (RFC 768).
  if (!d.payload.empty()) std::memcpy(udp + 8, d.payload.data(), d.payload.size());
  return f;
}

PcapWriter::PcapWriter(const std::string& path, PcapWriterConfig config)
    : path_(path), config_(config) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
  // The global header in host byte order: readers detect the order from the magic.
  struct {
    uint32_t magic;
    uint16_t major, minor;
    int32_t thiszone;
    uint32_t sigfigs, snaplen, network;
  } header{config_.nanosecond ? kMagicNano : kMagicMicro, 2, 4, 0, 0, config_.snaplen, 1};
  static_assert(sizeof header == kGlobalHeaderSize);
  if (std::fwrite(&header, sizeof header, 1, file_) != 1) {
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error(path + ": write failed: " + std::strerror(errno));
  }
}

PcapWriter::~PcapWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void PcapWriter::Write(const UdpDatagram& datagram) {
  const std::vector<uint8_t> frame = EthernetUdpFrame(datagram, ip_id_++);
  WriteFrame(datagram.stamp_ns, frame, static_cast<uint32_t>(frame.size()));
}

void PcapWriter::WriteFrame(int64_t stamp_ns, std::span<const uint8_t> frame,
                            uint32_t original_length) {
  if (file_ == nullptr) throw std::logic_error(path_ + ": write after close");
  if (stamp_ns < 0) throw std::invalid_argument(path_ + ": negative record stamp");
  const uint32_t caplen = static_cast<uint32_t>(std::min<size_t>(frame.size(), config_.snaplen));
  const int64_t divisor = config_.nanosecond ? 1 : 1000;
  const uint32_t record[4] = {static_cast<uint32_t>(stamp_ns / 1'000'000'000),
                              static_cast<uint32_t>(stamp_ns % 1'000'000'000 / divisor), caplen,
                              std::max(original_length, caplen)};
  if (std::fwrite(record, sizeof record, 1, file_) != 1 ||
      (caplen > 0 && std::fwrite(frame.data(), caplen, 1, file_) != 1)) {
    throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
  }
  ++records_;
}

void PcapWriter::Flush() {
  if (file_ != nullptr && std::fflush(file_) != 0) {
    throw std::runtime_error(path_ + ": flush failed: " + std::strerror(errno));
  }
}

void PcapWriter::Close() {
  if (file_ == nullptr) return;
  const int r = std::fclose(file_);
  file_ = nullptr;
  if (r != 0) throw std::runtime_error(path_ + ": close failed: " + std::strerror(errno));
}

}  // namespace navgraph::net
