// The HDL-32E packet writer (the simulator's output): every packet of the real capture,
// read into blocks by plain byte offsets and written again, comes out byte for byte;
// and what it writes decodes to the ranges it was given.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "net/pcap_file.hpp"
#include "velodyne/hdl32e.hpp"
#include "velodyne/hdl32e_encoder.hpp"

namespace navgraph::velodyne {
namespace {

const char kCapture[] = NAVGRAPH_DATA_DIR "/hdl32e/sample_velodyne_hdl32.pcap";

TEST(Hdl32eEncoder, RewritesTheRealCaptureByteForByte) {
  const auto packets = net::ReadUdpDatagrams(kCapture);
  ASSERT_EQ(packets.size(), 500u);
  std::array<uint8_t, kPacketBytes> out{};
  for (const auto& d : packets) {
    const std::vector<uint8_t>& in = d.payload;
    ASSERT_EQ(in.size(), kPacketBytes);
    std::array<FiringBlock, kBlocksPerPacket> blocks{};
    for (int b = 0; b < kBlocksPerPacket; ++b) {
      const uint8_t* p = in.data() + b * kBlockBytes;
      blocks[b].azimuth = static_cast<uint16_t>(p[2] | p[3] << 8);
      for (int k = 0; k < kHdl32eLasers; ++k) {
        blocks[b].distance[k] = static_cast<uint16_t>(p[4 + 3 * k] | p[5 + 3 * k] << 8);
        blocks[b].intensity[k] = p[6 + 3 * k];
      }
    }
    const uint32_t stamp = in[1200] | in[1201] << 8 | in[1202] << 16 | uint32_t{in[1203]} << 24;
    EncodePacket(blocks, stamp, static_cast<ReturnMode>(in[1204]), out);
    ASSERT_TRUE(std::equal(out.begin(), out.end(), in.begin()));
  }
}

TEST(Hdl32eEncoder, WrittenRangesDecodeBack) {
  std::array<FiringBlock, kBlocksPerPacket> blocks{};
  for (int b = 0; b < kBlocksPerPacket; ++b) {
    blocks[b].azimuth = static_cast<uint16_t>(35950 + 16 * b);  // wraps past 0 in the packet
    for (int k = 0; k < kHdl32eLasers; ++k) {
      blocks[b].distance[k] = DistanceCounts(2.0 + 0.25 * k + 0.001 * b);
      blocks[b].intensity[k] = static_cast<uint8_t>(k * 7);
    }
  }
  std::array<uint8_t, kPacketBytes> bytes{};
  EncodePacket(blocks, 123456789, ReturnMode::kStrongest, bytes);
  PacketDecoder decoder;
  std::vector<msgs::Point> points;
  DecodedPacket info;
  ASSERT_EQ(decoder.Decode(bytes, &points, &info), DecodedPacket::Status::kDecoded);
  EXPECT_EQ(info.timestamp_us, 123456789u);
  ASSERT_EQ(points.size(), 12u * 32u);
  EXPECT_EQ(decoder.stats().bad_blocks, 0u);
  for (int b = 0; b < kBlocksPerPacket; ++b) {
    for (int k = 0; k < kHdl32eLasers; ++k) {
      const msgs::Point& p = points[b * 32 + k];
      const double range = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      EXPECT_NEAR(range, 2.0 + 0.25 * k + 0.001 * b, 0.0011) << b << " " << k;  // 2 mm units
      EXPECT_EQ(p.intensity, static_cast<float>(k * 7));
    }
  }
}

TEST(Hdl32eEncoder, DistanceCountsRoundAndRejectWhatTheSensorCannotSay) {
  EXPECT_EQ(DistanceCounts(1.0), 500);
  EXPECT_EQ(DistanceCounts(1.0009), 500);
  EXPECT_EQ(DistanceCounts(1.0011), 501);
  EXPECT_EQ(DistanceCounts(131.07), 65535);
  EXPECT_EQ(DistanceCounts(131.1), 0);
  EXPECT_EQ(DistanceCounts(0.0), 0);
  EXPECT_EQ(DistanceCounts(-3.0), 0);
  EXPECT_EQ(DistanceCounts(std::nan("")), 0);
  EXPECT_EQ(DistanceCounts(INFINITY), 0);
}

}  // namespace
}  // namespace navgraph::velodyne
