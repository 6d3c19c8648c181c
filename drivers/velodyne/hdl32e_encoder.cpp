#include "velodyne/hdl32e_encoder.hpp"

#include <cmath>

namespace navgraph::velodyne {
namespace {

void PutLe16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}

}  // namespace

void EncodePacket(std::span<const FiringBlock, kBlocksPerPacket> blocks, uint32_t timestamp_us,
                  ReturnMode mode, std::span<uint8_t, kPacketBytes> out) {
  uint8_t* p = out.data();
  for (const FiringBlock& b : blocks) {
    p[0] = 0xFF;  // the flag 0xEEFF, little-endian
    p[1] = 0xEE;
    PutLe16(p + 2, static_cast<uint16_t>(b.azimuth % 36000));
    for (int k = 0; k < kHdl32eLasers; ++k) {
      PutLe16(p + 4 + 3 * k, b.distance[k]);
      p[4 + 3 * k + 2] = b.intensity[k];
    }
    p += kBlockBytes;
  }
  p[0] = static_cast<uint8_t>(timestamp_us);
  p[1] = static_cast<uint8_t>(timestamp_us >> 8);
  p[2] = static_cast<uint8_t>(timestamp_us >> 16);
  p[3] = static_cast<uint8_t>(timestamp_us >> 24);
  p[4] = static_cast<uint8_t>(mode);
  p[5] = kProductHdl32e;
}

}  // namespace navgraph::velodyne
