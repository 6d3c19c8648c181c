// Fuzz target: the HDL-32E decoder and the revolution assembler on arbitrary bytes. The
// input is cut into packets: each 2-byte length prefix (mod 1300) is followed by that
// many bytes, so that whole 1206-byte packets and every wrong size are reached. Every
// point must be finite and within the range gate, every point time non-negative.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "velodyne/hdl32e.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace navgraph::velodyne;
  RevolutionAssembler assembler({.emit_partial = true}, {.min_range = 0.5});
  std::vector<Revolution> done;
  int64_t receive_ns = 1'700'000'000'000'000'000;
  size_t at = 0;
  while (at + 2 <= size) {
    size_t length = (data[at] | data[at + 1] << 8) % 1300;
    // Lengths 1200..1299 map onto a whole packet most of the time.
    if (length >= 1200) length = kPacketBytes;
    at += 2;
    length = std::min(length, size - at);
    assembler.Add(std::span<const uint8_t>(data + at, length), receive_ns, &done);
    receive_ns += 553'000;
    at += length;
  }
  if (auto last = assembler.Flush()) done.push_back(std::move(*last));
  size_t points = 0;
  for (const Revolution& r : done) {
    for (const auto& p : r.cloud.points) {
      const float range = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      if (!std::isfinite(range) || range > 130.5f || range < 0.49f || !(p.time >= 0.f) ||
          !std::isfinite(p.time) || p.ring >= kHdl32eLasers) {
        std::abort();
      }
    }
    points += r.cloud.points.size();
  }
  if (points != assembler.stats().points) std::abort();  // nothing lost or invented
  return 0;
}
