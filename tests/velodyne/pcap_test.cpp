// drivers/net: the pcap reader on the real capture and on broken and odd files, the
// writer read back by the reader and by tcpdump, UDP URLs and sockets over loopback.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "net/pcap_file.hpp"
#include "net/udp_socket.hpp"
#include "packet_builder.hpp"

namespace navgraph::net {
namespace {

using ::testing::HasSubstr;
using velodyne::testing::Datagram;
using velodyne::testing::kCapture;
using velodyne::testing::MakePacket;
using velodyne::testing::TempPath;

std::vector<uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string WriteBytes(const std::string& name, const std::vector<uint8_t>& bytes) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  return path;
}

void Append32(std::vector<uint8_t>* v, uint32_t x) {
  for (int i = 0; i < 4; ++i) v->push_back(static_cast<uint8_t>(x >> (8 * i)));
}

// A classic little-endian µs pcap with the given link type and frames (stored whole).
std::vector<uint8_t> PcapBytes(uint32_t link_type,
                               const std::vector<std::vector<uint8_t>>& frames) {
  std::vector<uint8_t> v;
  Append32(&v, 0xa1b2c3d4);
  v.insert(v.end(), {2, 0, 4, 0});
  Append32(&v, 0);
  Append32(&v, 0);
  Append32(&v, 65535);
  Append32(&v, link_type);
  uint32_t t = 1000;
  for (const auto& f : frames) {
    Append32(&v, t++);
    Append32(&v, 0);
    Append32(&v, static_cast<uint32_t>(f.size()));
    Append32(&v, static_cast<uint32_t>(f.size()));
    v.insert(v.end(), f.begin(), f.end());
  }
  return v;
}

std::vector<UdpDatagram> ReadAll(PcapReader& reader) {
  std::vector<UdpDatagram> out;
  UdpDatagram d;
  while (reader.Next(&d)) out.push_back(d);
  return out;
}

TEST(PcapReader, ReadsTheRealCapture) {
  PcapStats stats;
  const auto datagrams = ReadUdpDatagrams(kCapture, {.destination_port = 2368}, &stats);
  ASSERT_EQ(datagrams.size(), 500u);  // README: 500 data packets
  EXPECT_EQ(stats.records, 500u);
  EXPECT_EQ(stats.datagrams, 500u);
  EXPECT_EQ(datagrams.front().file_offset, 24u);
  for (size_t i = 0; i < datagrams.size(); ++i) {
    EXPECT_EQ(datagrams[i].payload.size(), 1206u);
    EXPECT_EQ(datagrams[i].destination_port, 2368);
    EXPECT_EQ(datagrams[i].record_index, i);
    if (i > 0) {
      EXPECT_GT(datagrams[i].stamp_ns, datagrams[i - 1].stamp_ns);
      EXPECT_EQ(datagrams[i].file_offset, datagrams[i - 1].file_offset + 16 + 14 + 20 + 8 + 1206);
    }
  }
  // tcpdump -nn: 192.168.17.162.443 > 192.168.3.255.2368
  EXPECT_EQ(datagrams.front().source_address, 0xC0A811A2u);
  EXPECT_EQ(datagrams.front().destination_address, 0xC0A803FFu);
  EXPECT_EQ(datagrams.front().source_port, 443);
}

TEST(PcapReader, PortFilterSkipsAndCountsOtherPorts) {
  PcapStats stats;
  const auto datagrams = ReadUdpDatagrams(kCapture, {.destination_port = 8308}, &stats);
  EXPECT_TRUE(datagrams.empty());
  EXPECT_EQ(stats.other_port, 500u);
}

TEST(PcapReader, ReadsFromMemoryLikeFromAFile) {
  const auto bytes = ReadBytes(kCapture);
  PcapReader reader(bytes, "capture-in-memory");
  const auto datagrams = ReadAll(reader);
  ASSERT_EQ(datagrams.size(), 500u);
  EXPECT_EQ(datagrams[7].payload, ReadUdpDatagrams(kCapture)[7].payload);
}

// A file cut anywhere keeps every whole record before the cut and names the byte where
// the incomplete record starts.
class TruncatedPcap : public ::testing::TestWithParam<int> {};

TEST_P(TruncatedPcap, KeepsTheGoodRecordsAndNamesTheByte) {
  const auto full = ReadBytes(kCapture);
  const auto records = ReadUdpDatagrams(kCapture);
  const size_t whole = static_cast<size_t>(GetParam());                  // records before the cut
  for (const size_t into : {size_t{5}, size_t{16}, size_t{16 + 700}}) {  // header, data
    const uint64_t record_start = records[whole].file_offset;
    std::vector<uint8_t> cut(full.begin(), full.begin() + static_cast<long>(record_start + into));
    const std::string path = WriteBytes("cut.pcap", cut);
    PcapReader reader(path);
    const auto kept = ReadAll(reader);
    ASSERT_EQ(kept.size(), whole) << "cut " << into << " bytes into record " << whole;
    for (size_t i = 0; i < whole; ++i) EXPECT_EQ(kept[i].payload, records[i].payload);
    EXPECT_THAT(reader.error(),
                HasSubstr(path + ": truncated at byte " + std::to_string(record_start)));
    EXPECT_THAT(reader.error(), HasSubstr("record " + std::to_string(whole)));
    EXPECT_THROW(ReadUdpDatagrams(path), std::runtime_error);
  }
}

INSTANTIATE_TEST_SUITE_P(Records, TruncatedPcap, ::testing::Values(0, 1, 250, 499));

TEST(PcapReader, TruncatedGlobalHeaderIsAnErrorNamingTheByte) {
  const auto full = ReadBytes(kCapture);
  for (const size_t size : {size_t{2}, size_t{10}, size_t{23}}) {
    const std::string path =
        WriteBytes("header.pcap", std::vector<uint8_t>(full.begin(), full.begin() + size));
    try {
      PcapReader reader(path);
      FAIL() << "no error for a " << size << "-byte file";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path + ": truncated at byte " + std::to_string(size)));
    }
  }
}

TEST(PcapReader, WrongMagicNamesTheFile) {
  const std::string path =
      WriteBytes("text.pcap", {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd', '\n', 0,
                               0,   0,   0,   0,   0,   0,   0,   0,   0,   0,   0,   0,    0});
  try {
    PcapReader reader(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ": wrong magic 0x68656c6c at byte 0"));
  }
}

TEST(PcapReader, UnsupportedLinkTypeNamesIt) {
  const std::string path = WriteBytes("wifi.pcap", PcapBytes(105, {{1, 2, 3}}));
  try {
    PcapReader reader(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path + ": unsupported link type 105 (IEEE802_11)"));
  }
}

TEST(PcapReader, HeaderLibpcapRejectsIsNamed) {
  auto bytes = PcapBytes(1, {});
  bytes[4] = 9;  // major version 9
  try {
    PcapReader reader(bytes, "v9.pcap");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("v9.pcap: not a readable capture: "));
  }
}

TEST(PcapReader, MissingFileNamesIt) {
  EXPECT_THROW(
      {
        try {
          PcapReader reader("/nonexistent/x.pcap");
        } catch (const std::runtime_error& e) {
          EXPECT_THAT(e.what(), HasSubstr("/nonexistent/x.pcap: cannot open"));
          throw;
        }
      },
      std::runtime_error);
}

// Each kind of traffic lands in its own counter; only the UDP datagrams come out.
TEST(PcapReader, SkipsAndCountsTrafficThatIsNotUdpOverIpv4) {
  const std::vector<uint8_t> payload = {1, 2, 3, 4, 5};
  const auto udp = EthernetUdpFrame(Datagram(payload, 0));
  auto with = [&](size_t at, std::initializer_list<uint8_t> bytes) {
    auto f = udp;
    std::copy(bytes.begin(), bytes.end(), f.begin() + static_cast<long>(at));
    return f;
  };
  auto vlan = udp;  // 802.1Q tag inserted after the MACs
  vlan.insert(vlan.begin() + 12, {0x81, 0x00, 0x00, 0x05});
  auto arp = with(12, {0x08, 0x06});
  auto ipv6 = with(12, {0x86, 0xdd});
  auto tcp = with(14 + 9, {6});
  auto fragment = with(14 + 6, {0x20, 0x00});   // more fragments
  auto fragment2 = with(14 + 6, {0x00, 0x10});  // a later fragment
  auto bad_udp_length = with(14 + 20 + 4, {0x10, 0x00});
  auto bad_version = with(14, {0x65});
  auto other_port = with(14 + 20 + 2, {0x1f, 0x90});  // 8080

  std::vector<uint8_t> bytes = PcapBytes(
      1, {udp, vlan, arp, ipv6, tcp, fragment, fragment2, bad_udp_length, bad_version, other_port});
  // A record cut by the snap length: caplen 30 of 47 bytes on the wire.
  Append32(&bytes, 2000);
  Append32(&bytes, 0);
  Append32(&bytes, 30);
  Append32(&bytes, static_cast<uint32_t>(udp.size()));
  bytes.insert(bytes.end(), udp.begin(), udp.begin() + 30);

  PcapReader reader(bytes, "mixed.pcap", {.destination_port = 2368});
  const auto datagrams = ReadAll(reader);
  EXPECT_TRUE(reader.error().empty()) << reader.error();
  ASSERT_EQ(datagrams.size(), 2u);
  EXPECT_EQ(datagrams[0].payload, payload);
  EXPECT_EQ(datagrams[1].payload, payload);  // through the VLAN tag
  const PcapStats& s = reader.stats();
  EXPECT_EQ(s.records, 11u);
  EXPECT_EQ(s.non_ipv4, 2u);
  EXPECT_EQ(s.non_udp, 1u);
  EXPECT_EQ(s.fragments, 2u);
  EXPECT_EQ(s.malformed, 2u);
  EXPECT_EQ(s.other_port, 1u);
  EXPECT_EQ(s.truncated_records, 1u);
  EXPECT_EQ(s.datagrams + s.non_ipv4 + s.non_udp + s.fragments + s.malformed + s.other_port +
                s.truncated_records,
            s.records);
}

// Linux cooked (SLL, SLL2), raw IPv4 and BSD loopback captures carry the same datagram.
TEST(PcapReader, ReadsCookedRawAndLoopbackLinkTypes) {
  const std::vector<uint8_t> payload = {9, 8, 7};
  const auto eth = EthernetUdpFrame(Datagram(payload, 0));
  const std::vector<uint8_t> ip(eth.begin() + 14, eth.end());
  auto prefixed = [&](std::vector<uint8_t> head) {
    head.insert(head.end(), ip.begin(), ip.end());
    return head;
  };
  std::vector<uint8_t> sll(16, 0);
  sll[14] = 0x08;
  std::vector<uint8_t> sll2(20, 0);
  sll2[0] = 0x08;
  struct Case {
    uint32_t link_type;
    std::vector<uint8_t> frame;
  };
  for (const Case& c : {Case{113, prefixed(sll)}, Case{276, prefixed(sll2)}, Case{101, ip},
                        Case{228, ip}, Case{0, prefixed({2, 0, 0, 0})}}) {
    PcapReader reader(PcapBytes(c.link_type, {c.frame}), "link.pcap");
    const auto datagrams = ReadAll(reader);
    ASSERT_EQ(datagrams.size(), 1u) << "link type " << c.link_type;
    EXPECT_EQ(datagrams[0].payload, payload);
    EXPECT_EQ(datagrams[0].destination_port, 2368);
  }
}

// A minimal pcapng (RFC draft "PCAP Next Generation"): section header, one Ethernet
// interface with the default µs resolution, one enhanced packet block per frame.
std::vector<uint8_t> PcapngBytes(
    const std::vector<std::pair<uint64_t, std::vector<uint8_t>>>& frames) {
  std::vector<uint8_t> v;
  Append32(&v, 0x0A0D0D0A);  // section header block
  Append32(&v, 28);
  Append32(&v, 0x1A2B3C4D);
  v.insert(v.end(), {1, 0, 0, 0});                                      // version 1.0
  v.insert(v.end(), {0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff});  // length unknown
  Append32(&v, 28);
  Append32(&v, 1);  // interface description block
  Append32(&v, 20);
  v.insert(v.end(), {1, 0, 0, 0});  // LINKTYPE_ETHERNET, reserved
  Append32(&v, 65535);
  Append32(&v, 20);
  for (const auto& [stamp_us, frame] : frames) {
    const uint32_t padded = (static_cast<uint32_t>(frame.size()) + 3) / 4 * 4;
    Append32(&v, 6);  // enhanced packet block
    Append32(&v, 32 + padded);
    Append32(&v, 0);
    Append32(&v, static_cast<uint32_t>(stamp_us >> 32));
    Append32(&v, static_cast<uint32_t>(stamp_us));
    Append32(&v, static_cast<uint32_t>(frame.size()));
    Append32(&v, static_cast<uint32_t>(frame.size()));
    v.insert(v.end(), frame.begin(), frame.end());
    v.resize(v.size() + padded - frame.size(), 0);
    Append32(&v, 32 + padded);
  }
  return v;
}

TEST(PcapReader, ReadsPcapngThroughLibpcap) {
  std::vector<std::pair<uint64_t, std::vector<uint8_t>>> frames;
  for (uint32_t i = 0; i < 3; ++i) {
    frames.emplace_back(1'700'000'000'000'000 + i * 553,
                        EthernetUdpFrame(Datagram(MakePacket({.timestamp_us = i}), 0)));
  }
  const auto bytes = PcapngBytes(frames);
  PcapReader reader(bytes, "capture.pcapng");
  EXPECT_TRUE(reader.pcapng());
  const auto datagrams = ReadAll(reader);
  ASSERT_EQ(datagrams.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(datagrams[i].stamp_ns, static_cast<int64_t>(frames[i].first) * 1000);
    EXPECT_EQ(datagrams[i].payload, MakePacket({.timestamp_us = static_cast<uint32_t>(i)}));
  }
  EXPECT_TRUE(reader.error().empty());
  // Cut inside the third block: two datagrams, then an error naming the record.
  PcapReader cut(std::span<const uint8_t>(bytes.data(), bytes.size() - 100), "cut.pcapng");
  EXPECT_EQ(ReadAll(cut).size(), 2u);
  EXPECT_THAT(cut.error(), HasSubstr("cut.pcapng: after record 2 (pcapng: byte offsets not "
                                     "tracked): record 2 is incomplete"));
}

TEST(PcapWriter, RoundTripsDatagramsAndStamps) {
  for (const bool ns : {false, true}) {
    const std::string path = TempPath(ns ? "ns.pcap" : "us.pcap");
    std::vector<UdpDatagram> written;
    {
      PcapWriter writer(path, {.nanosecond = ns});
      for (int i = 0; i < 5; ++i) {
        written.push_back(Datagram(MakePacket({.timestamp_us = static_cast<uint32_t>(i)}),
                                   1'700'000'000'123'456'789 + i * 552'960, 2368));
        writer.Write(written.back());
      }
      written.push_back(Datagram({}, 1'700'000'001'000'000'000, 9));  // empty payload
      writer.Write(written.back());
    }
    const auto read = ReadUdpDatagrams(path);
    ASSERT_EQ(read.size(), written.size());
    for (size_t i = 0; i < read.size(); ++i) {
      EXPECT_EQ(read[i].payload, written[i].payload);
      EXPECT_EQ(read[i].source_address, written[i].source_address);
      EXPECT_EQ(read[i].destination_address, written[i].destination_address);
      EXPECT_EQ(read[i].source_port, written[i].source_port);
      EXPECT_EQ(read[i].destination_port, written[i].destination_port);
      const int64_t expected = ns ? written[i].stamp_ns : written[i].stamp_ns / 1000 * 1000;
      EXPECT_EQ(read[i].stamp_ns, expected);
    }
  }
}

TEST(PcapWriter, WritesAValidIpv4HeaderChecksum) {
  const auto frame = EthernetUdpFrame(Datagram(MakePacket({}), 0), 0x1234);
  const std::span<const uint8_t> ip(frame.data() + 14, 20);
  EXPECT_EQ(Ipv4Checksum(ip), 0);  // the sum over a header with its checksum is 0xffff
  EXPECT_NE(ip[10] | ip[11], 0);
}

TEST(PcapWriter, RejectsPayloadsBeyondTheIpv4Limit) {
  PcapWriter writer(TempPath("big.pcap"));
  EXPECT_THROW(writer.Write(Datagram(std::vector<uint8_t>(65508), 0)), std::invalid_argument);
}

// tcpdump (libpcap's own reader, and its IPv4 checksum check under -v) reads what we
// wrote, record for record.
TEST(PcapWriter, TcpdumpReadsTheFile) {
  const std::string path = TempPath("tcpdump.pcap");
  {
    PcapWriter writer(path);
    for (int i = 0; i < 3; ++i) writer.Write(Datagram(MakePacket({}), 1'700'000'000'000'000'000));
  }
  FILE* pipe = popen(("tcpdump -r '" + path + "' -nn -v 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) out += buf;
  const int status = pclose(pipe);
  ASSERT_NE(WEXITSTATUS(status), 127)
      << "tcpdump is not installed (apt-get install tcpdump): " << out;
  ASSERT_EQ(WEXITSTATUS(status), 0) << out;
  size_t lines = 0;
  for (size_t at = out.find("192.168.1.201.2368 > 255.255.255.255.2368: UDP, length 1206");
       at != std::string::npos;
       at = out.find("192.168.1.201.2368 > 255.255.255.255.2368: UDP, length 1206", at + 1)) {
    ++lines;
  }
  EXPECT_EQ(lines, 3u) << out;
  EXPECT_THAT(out, ::testing::Not(HasSubstr("bad cksum"))) << out;
}

TEST(UdpUrl, ParsesAndRejectsWithClearErrors) {
  const UdpEndpoint e = ParseUdpUrl("udp://0.0.0.0:2368");
  EXPECT_EQ(e.host, "0.0.0.0");
  EXPECT_EQ(e.port, 2368);
  struct Bad {
    const char* url;
    const char* why;
  };
  for (const Bad& b : {Bad{"tcp://1.2.3.4:5", "does not start with udp://"},
                       Bad{"udp://1.2.3.4", "no :PORT"}, Bad{"udp://:5", "no address"},
                       Bad{"udp://localhost:5", "'localhost' is not a dotted IPv4 address"},
                       Bad{"udp://1.2.3.4:70000", "port '70000' is not a number in 0..65535"},
                       Bad{"udp://1.2.3.4:x1", "port 'x1'"}}) {
    try {
      ParseUdpUrl(b.url);
      FAIL() << b.url;
    } catch (const std::invalid_argument& ex) {
      EXPECT_THAT(ex.what(), HasSubstr(std::string("bad UDP URL '") + b.url + "'"));
      EXPECT_THAT(ex.what(), HasSubstr(b.why));
    }
  }
}

TEST(UdpSocket, LoopbackDeliversDatagramsAndFlagsOversizedOnes) {
  UdpReceiver receiver({.bind = {"127.0.0.1", 0}, .max_datagram_bytes = 1206});
  ASSERT_NE(receiver.port(), 0);
  EXPECT_GT(receiver.actual_receive_buffer(), 0);
  UdpSender sender({"127.0.0.1", receiver.port()});
  const auto packet = MakePacket({});
  sender.Send(packet);
  sender.Send(std::vector<uint8_t>(1500, 7));
  ReceivedDatagram d;
  ASSERT_TRUE(receiver.Receive(std::chrono::seconds(5), &d));
  EXPECT_EQ(d.payload, packet);
  EXPECT_FALSE(d.truncated);
  EXPECT_EQ(d.source_address, 0x7f000001u);
  EXPECT_GT(d.receive_time_ns, 1'600'000'000'000'000'000);  // CLOCK_REALTIME, after 2020
  ASSERT_TRUE(receiver.Receive(std::chrono::seconds(5), &d));
  EXPECT_TRUE(d.truncated);
  EXPECT_EQ(d.size, 1500u);
  EXPECT_EQ(d.payload.size(), 1206u);
  EXPECT_FALSE(receiver.Receive(std::chrono::milliseconds(10), &d));  // nothing more
}

TEST(UdpSocket, BindErrorNamesTheEndpoint) {
  UdpReceiver first({.bind = {"127.0.0.1", 0}});
  try {
    UdpReceiver second({.bind = {"10.255.255.254", first.port()}});  // not a local address
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("udp://10.255.255.254:" + std::to_string(first.port()) + ": bind"));
  }
}

}  // namespace
}  // namespace navgraph::net
