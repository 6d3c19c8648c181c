#pragma once

// HDL-32E data packets -> points -> revolutions.
//
// Packet (HDL-32E User's Manual, Appendix B): a 1206-byte UDP payload of 12 firing
// blocks of 100 bytes — flag 0xEEFF (bytes FF EE), azimuth uint16 LE in 0.01°, then 32
// × (distance uint16 LE in 2 mm, intensity uint8) in firing order — then a uint32 LE
// timestamp in µs past the top of the hour and two factory bytes (return mode 0x37
// strongest / 0x38 last / 0x39 dual; product id 0x21 = HDL-32E).
//
// Timing (Appendix E): the 32 lasers fire 1.152 µs apart in a 46.08 µs cycle, one block
// per cycle (dual return: a pair of blocks per cycle with the same azimuth). The
// timestamp is written at the END of packet creation: the last firing of the packet is
// at the timestamp, the first at timestamp - 542.592 µs (11 × 46.08 + 31 × 1.152).
//
// Frame (ROS REP 103 / Velodyne convention): x forward (azimuth 0), y left, z up, origin
// on the rotation axis at the height of the beam origins. The azimuth counts clockwise
// seen from above, so a return at azimuth a and elevation e lies at
// (r cos e cos a, -r cos e sin a, r sin e).

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "navgraph/msgs/messages.hpp"
#include "velodyne/calibration.hpp"

namespace navgraph::velodyne {

inline constexpr size_t kPacketBytes = 1206;
inline constexpr int kBlocksPerPacket = 12;
inline constexpr int kBlockBytes = 100;
inline constexpr uint16_t kBlockFlag = 0xEEFF;  // stored as FF EE (little-endian)
inline constexpr uint8_t kProductHdl32e = 0x21;
inline constexpr double kFiringCycleUs = 46.08;  // one block: 32 firings + recharge
inline constexpr double kLaserSpacingUs = 1.152;
inline constexpr uint32_t kMicrosPerHour = 3'600'000'000u;

enum class ReturnMode : uint8_t { kStrongest = 0x37, kLast = 0x38, kDual = 0x39 };

// Which returns of a dual-return packet become points.
enum class DualReturns {
  kBoth,       // both; the second is dropped where it equals the first (same range)
  kStrongest,  // the second block of each pair (strongest, or second strongest when
               // the last return is also the strongest)
  kLast,       // the first block of each pair (last return)
};

struct DecoderConfig {
  // Returns nearer than this are dropped [m]. On a vehicle, the lower lasers see the
  // mount and the roof: ≈21.6% of the sample capture's returns lie under 1 m.
  double min_range = 1.0;
  // Returns farther than this are dropped [m] (rated range 80-100 m; larger values are
  // multipath or noise).
  double max_range = 130.0;
  DualReturns dual_returns = DualReturns::kBoth;
  // Early HDL-32E firmware leaves the two factory bytes 0; true decodes such packets as
  // HDL-32E strongest-return packets instead of counting them foreign.
  bool accept_unset_factory_bytes = false;
};

// "" or one message per violated constraint, naming the field and its value.
std::string Validate(const DecoderConfig& config);

// Counters of the decoder and the assembler. Every offered packet lands in exactly one
// of decoded, bad_size, foreign_model, bad_return_mode.
struct DecoderStats {
  uint64_t packets = 0;          // offered to Decode
  uint64_t decoded = 0;          // decoded (possibly with some blocks rejected)
  uint64_t bad_size = 0;         // payload not 1206 bytes (e.g. 512-byte position packets)
  uint64_t foreign_model = 0;    // product byte not 0x21 (e.g. 0x22 VLP-16): not decoded
  uint64_t bad_return_mode = 0;  // return mode byte not 0x37/0x38/0x39: not decoded
  uint64_t bad_blocks = 0;       // blocks with a flag other than 0xEEFF or an azimuth >= 36000
  uint64_t points = 0;           // points produced
  uint64_t no_return = 0;        // zero-range slots (no echo)
  uint64_t gated = 0;            // returns outside [min_range, max_range]
  // Assembler only.
  uint64_t revolutions = 0;          // full revolutions emitted
  uint64_t partial_revolutions = 0;  // partial ones (first, last, around gaps), kept or not
  uint64_t partial_emitted = 0;      // ... of which emitted (emit_partial)
  uint64_t time_backwards = 0;       // packets stamped before the previous one
  uint64_t time_gaps = 0;            // packets more than max_gap_s after the previous one

  std::string ToString() const;  // one line, for logs
};

// One decoded packet. Points are appended to a caller's vector; a firing records where
// its points start there, so that a revolution can be cut between two firings.
struct DecodedPacket {
  struct Firing {
    uint16_t azimuth = 0;      // [0.01°], of the first laser of the cycle
    uint32_t first_point = 0;  // index of its first point in the output vector
    float time = 0.f;          // of its first laser, from the packet's first firing [s]
  };
  enum class Status { kDecoded, kBadSize, kForeignModel, kBadReturnMode };
  Status status = Status::kDecoded;
  ReturnMode mode = ReturnMode::kStrongest;
  uint32_t timestamp_us = 0;          // µs past the top of the hour of the LAST firing
  double first_firing_offset_us = 0;  // the first firing is this long before timestamp_us
  int num_firings = 0;
  std::array<Firing, kBlocksPerPacket> firings{};
};

// Decodes packets into points. Point time is relative to the packet's first firing.
// Thread-compatible; Decode does not allocate beyond growing the output vector.
class PacketDecoder {
 public:
  // Throws std::invalid_argument with Validate's message.
  explicit PacketDecoder(const DecoderConfig& config = {},
                         const Calibration& calibration = Hdl32eCalibration());

  // Decodes `packet`, appending its points to *points; never throws for bad bytes. A
  // block with a bad flag is rejected (counted) and the others decoded; a packet of the
  // wrong size, model or return mode yields no points, and so does one without a single
  // valid block (num_firings = 0: its azimuths are unknown). Returns the packet's status.
  DecodedPacket::Status Decode(std::span<const uint8_t> packet, std::vector<msgs::Point>* points,
                               DecodedPacket* info);

  const DecoderStats& stats() const { return stats_; }
  const DecoderConfig& config() const { return config_; }
  const Calibration& calibration() const { return calibration_; }

 private:
  friend class RevolutionAssembler;  // adds its counters to stats_

  struct LaserTable {
    float cos_vert, sin_vert, vert_offset, horiz_offset, distance_correction;
    float cos_rot, sin_rot;  // of the rotational correction
    uint16_t ring;
    bool rotated;  // rotational correction or horizontal offset non-zero
  };

  DecoderConfig config_;
  Calibration calibration_;
  std::array<LaserTable, kHdl32eLasers> lasers_{};
  // cos and sin of the 36000 encoder azimuths (0.01° steps), shared by all decoders.
  const float* cos_azimuth_ = nullptr;
  const float* sin_azimuth_ = nullptr;
  std::array<float, kHdl32eLasers> laser_time_{};  // laser j fires j × 1.152 µs in [s]
  std::vector<msgs::Point> packet_points_;         // one packet's points, before the copy out
  uint16_t last_delta_ = 0;  // azimuth step between firings seen last [0.01°]
  DecoderStats stats_;
};

struct AssemblerConfig {
  // A revolution ends where the azimuth crosses this angle [deg, 0..360). 0 cuts in
  // front of the sensor (on the x axis); 180 cuts behind it, keeping the view ahead whole.
  double cut_azimuth_deg = 0.0;
  // Partial revolutions (the first, the last at Flush, and those cut short by a gap or a
  // backwards stamp) are emitted with partial = true if set, else dropped (counted).
  bool emit_partial = false;
  // A packet more than this after the previous one ends the revolution in progress as
  // partial [s]. 10 Hz sends a packet every 0.55 ms; 0.05 s is ≈90 lost packets.
  double max_gap_s = 0.05;
  std::string frame_id = "velodyne";
};

std::string Validate(const AssemblerConfig& config);

struct Revolution {
  msgs::PointCloud cloud;  // header.stamp_ns = first firing; point.time from it [s]
  bool partial = false;    // does not span a whole turn from cut to cut
  uint32_t packets = 0;
};

// Assembles decoded packets into revolutions. Sensor time: the packet's µs past the
// hour plus a top-of-hour base chosen once, from the first packet's receive stamp (the
// hour that puts the sensor time nearest to it), then advanced by an hour whenever the
// µs counter wraps. Thread-compatible.
class RevolutionAssembler {
 public:
  // Throws std::invalid_argument with Validate's message.
  RevolutionAssembler(const AssemblerConfig& config, const DecoderConfig& decoder,
                      const Calibration& calibration = Hdl32eCalibration());

  // Decodes one packet received at `receive_stamp_ns` (pcap record time or host clock)
  // and appends the revolutions it completes to *done (usually none, sometimes one).
  void Add(std::span<const uint8_t> packet, int64_t receive_stamp_ns,
           std::vector<Revolution>* done);
  // End of input: the revolution in progress, if any and if emit_partial.
  std::optional<Revolution> Flush();

  const DecoderStats& stats() const { return decoder_.stats(); }
  const AssemblerConfig& config() const { return config_; }

 private:
  // Ends the current revolution; emits it into *done unless it is partial and partials
  // are dropped.
  void Finish(bool partial, std::vector<Revolution>* done);
  int64_t SensorStampNs(uint32_t timestamp_us, int64_t receive_stamp_ns);

  AssemblerConfig config_;
  PacketDecoder decoder_;
  uint16_t cut_ = 0;  // [0.01°]

  std::vector<msgs::Point> scratch_;  // the packet being decoded
  Revolution current_;
  bool has_current_ = false;
  bool current_from_cut_ = false;  // the current revolution began at a cut crossing
  int64_t current_stamp_ns_ = 0;
  std::optional<uint16_t> last_azimuth_;
  std::optional<int64_t> hour_base_;
  std::optional<uint32_t> last_timestamp_us_;
  int64_t last_stamp_ns_ = 0;
  uint64_t seq_ = 0;
};

}  // namespace navgraph::velodyne
