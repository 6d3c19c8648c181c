#pragma once

// Synthetic HDL-32E packets and small capture files for the driver tests.

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "net/pcap_file.hpp"

namespace navgraph::velodyne::testing {

inline constexpr char kCapture[] = NAVGRAPH_DATA_DIR "/hdl32e/sample_velodyne_hdl32.pcap";
inline constexpr char kCalibrationXml[] = NAVGRAPH_DATA_DIR "/hdl32e/32db.xml";
inline constexpr char kCalibrationYaml[] = NAVGRAPH_DATA_DIR "/hdl32e/32db.yaml";

// One 1206-byte data packet: blocks b = 0..11 at azimuth (first_azimuth + b * step)
// mod 36000, every laser at `distance` counts (2 mm) with intensity = laser index.
struct PacketSpec {
  uint16_t first_azimuth = 0;  // [0.01°]
  uint16_t step = 16;          // per block [0.01°] (10 Hz ≈ 16.6)
  uint16_t distance = 5000;    // [2 mm] = 10 m
  uint32_t timestamp_us = 1'000'000;
  uint8_t return_mode = 0x37;
  uint8_t product = 0x21;
};

inline std::vector<uint8_t> MakePacket(const PacketSpec& s) {
  std::vector<uint8_t> p(1206, 0);
  for (int b = 0; b < 12; ++b) {
    uint8_t* block = p.data() + b * 100;
    block[0] = 0xFF;
    block[1] = 0xEE;
    const int step_index = s.return_mode == 0x39 ? b / 2 : b;
    const uint16_t az = static_cast<uint16_t>((s.first_azimuth + step_index * s.step) % 36000);
    block[2] = static_cast<uint8_t>(az);
    block[3] = static_cast<uint8_t>(az >> 8);
    for (int j = 0; j < 32; ++j) {
      block[4 + j * 3] = static_cast<uint8_t>(s.distance);
      block[5 + j * 3] = static_cast<uint8_t>(s.distance >> 8);
      block[6 + j * 3] = static_cast<uint8_t>(j);
    }
  }
  for (int i = 0; i < 4; ++i) p[1200 + i] = static_cast<uint8_t>(s.timestamp_us >> (8 * i));
  p[1204] = s.return_mode;
  p[1205] = s.product;
  return p;
}

// Sets laser j of block b to `distance` counts.
inline void SetDistance(std::vector<uint8_t>* p, int block, int laser, uint16_t distance) {
  uint8_t* slot = p->data() + block * 100 + 4 + laser * 3;
  slot[0] = static_cast<uint8_t>(distance);
  slot[1] = static_cast<uint8_t>(distance >> 8);
}

inline net::UdpDatagram Datagram(std::vector<uint8_t> payload, int64_t stamp_ns,
                                 uint16_t port = 2368) {
  net::UdpDatagram d;
  d.stamp_ns = stamp_ns;
  d.source_address = 0xC0A801C9;       // 192.168.1.201, the HDL-32E default
  d.destination_address = 0xFFFFFFFF;  // broadcast
  d.source_port = 2368;
  d.destination_port = port;
  d.payload = std::move(payload);
  return d;
}

// A fresh path in the test's temporary directory.
inline std::string TempPath(const std::string& name) {
  // One directory per process: ctest may run the test executables in parallel.
  const auto dir = std::filesystem::temp_directory_path() /
                   ("navgraph_velodyne_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

}  // namespace navgraph::velodyne::testing
