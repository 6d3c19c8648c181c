#pragma once

// HDL-32E data packets written, the inverse of PacketDecoder: what the simulator sends
// on UDP 2368 and writes to pcap, byte-compatible with the real sensor (User's Manual
// Appendix B): 12 blocks of [FF EE, azimuth uint16 LE in 0.01°, 32 × (distance uint16 LE
// in 2 mm, intensity uint8)] in firing order, then the uint32 LE µs past the hour of the
// packet's last firing and the factory bytes (return mode, 0x21).

#include <array>
#include <cmath>
#include <cstdint>
#include <span>

#include "velodyne/hdl32e.hpp"

namespace navgraph::velodyne {

// One block: the azimuth at the start of its firing cycle and the 32 returns in firing
// order (laser k of the table; distance 0 = no return).
struct FiringBlock {
  uint16_t azimuth = 0;                            // [0.01°], 0..35999
  std::array<uint16_t, kHdl32eLasers> distance{};  // [2 mm]
  std::array<uint8_t, kHdl32eLasers> intensity{};
};

// A range in metres as the sensor reports it: 2 mm counts, rounded; 0 (no return) for
// a non-finite, non-positive or unrepresentable range (more than 65535 counts: ≥ 131.071 m).
// (Inline: the simulator calls it for every return.)
inline uint16_t DistanceCounts(double range_m) {
  // Also false for NaN; the upper bound keeps infinities out of the conversion.
  if (!(range_m > 0.0 && range_m < 131.071)) return 0;
  const double counts = std::floor(range_m * 500.0 + 0.5);  // round half up, no libm call
  return counts >= 65535.5 ? 0 : static_cast<uint16_t>(counts);
}

// Writes one packet into `out`. Azimuths ≥ 36000 are wrapped.
void EncodePacket(std::span<const FiringBlock, kBlocksPerPacket> blocks, uint32_t timestamp_us,
                  ReturnMode mode, std::span<uint8_t, kPacketBytes> out);

}  // namespace navgraph::velodyne
