#include "velodyne/hdl32e.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/violation.hpp"

namespace navgraph::velodyne {
namespace {

constexpr uint16_t kAzimuthSteps = 36000;  // 0.01° per step
constexpr double kDistanceUnitM = 0.002;   // Appendix B: 2 mm per distance count
// Largest plausible azimuth step between firing cycles [0.01°]. At the fastest spin
// (20 Hz) a cycle of 46.08 µs turns 0.33°; a bigger step comes from a lost block or
// garbage, and the previous step is used to interpolate instead.
constexpr uint16_t kMaxAzimuthStep = 100;
// A 10 Hz turn has ≈2170 firing cycles of 32 lasers: the first reservation of a
// revolution's points, so that filling it does not reallocate.
constexpr size_t kTypicalRevolutionPoints = 2200 * 32;
constexpr int64_t kHourNs = int64_t{kMicrosPerHour} * 1000;

uint16_t Le16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | p[1] << 8); }
uint32_t Le32(const uint8_t* p) {
  return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
}

uint16_t AzimuthDistance(uint16_t from, uint16_t to) {
  return static_cast<uint16_t>((to + kAzimuthSteps - from) % kAzimuthSteps);
}

// cos and sin of every encoder azimuth, 0.01° apart: built once, read-only after, shared
// by every decoder (a thread-safe function-local static of immutable data).
struct AzimuthTable {
  std::vector<float> cos, sin;
  AzimuthTable() : cos(kAzimuthSteps), sin(kAzimuthSteps) {
    for (int a = 0; a < kAzimuthSteps; ++a) {
      cos[a] = static_cast<float>(std::cos(a * 0.01 * M_PI / 180.0));
      sin[a] = static_cast<float>(std::sin(a * 0.01 * M_PI / 180.0));
    }
  }
};

const AzimuthTable& Azimuths() {
  static const AzimuthTable table;
  return table;
}

}  // namespace

std::string Validate(const DecoderConfig& c) {
  std::ostringstream out;
  if (!(c.min_range >= 0)) base::AddViolation(out, "min_range", c.min_range, "min_range >= 0");
  if (!(c.max_range > c.min_range))
    base::AddViolation(out, "max_range", c.max_range, "max_range > min_range");
  if (!(c.max_range <= 200)) base::AddViolation(out, "max_range", c.max_range, "max_range <= 200");
  return out.str();
}

std::string Validate(const AssemblerConfig& c) {
  std::ostringstream out;
  if (!(c.cut_azimuth_deg >= 0 && c.cut_azimuth_deg < 360)) {
    base::AddViolation(out, "cut_azimuth_deg", c.cut_azimuth_deg, "0 <= cut_azimuth_deg < 360");
  }
  if (!(c.max_gap_s > 0 && c.max_gap_s <= 3600)) {
    base::AddViolation(out, "max_gap_s", c.max_gap_s, "0 < max_gap_s <= 3600");
  }
  return out.str();
}

std::string DecoderStats::ToString() const {
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "packets %llu decoded %llu bad_size %llu foreign_model %llu bad_return_mode %llu "
      "bad_blocks %llu points %llu no_return %llu gated %llu revolutions %llu "
      "partial %llu (emitted %llu) time_backwards %llu time_gaps %llu",
      static_cast<unsigned long long>(packets), static_cast<unsigned long long>(decoded),
      static_cast<unsigned long long>(bad_size), static_cast<unsigned long long>(foreign_model),
      static_cast<unsigned long long>(bad_return_mode), static_cast<unsigned long long>(bad_blocks),
      static_cast<unsigned long long>(points), static_cast<unsigned long long>(no_return),
      static_cast<unsigned long long>(gated), static_cast<unsigned long long>(revolutions),
      static_cast<unsigned long long>(partial_revolutions),
      static_cast<unsigned long long>(partial_emitted),
      static_cast<unsigned long long>(time_backwards), static_cast<unsigned long long>(time_gaps));
  return buf;
}

// ---- PacketDecoder ----------------------------------------------------------------------

PacketDecoder::PacketDecoder(const DecoderConfig& config, const Calibration& calibration)
    : config_(config), calibration_(calibration) {
  if (const std::string e = Validate(config); !e.empty()) throw std::invalid_argument(e);
  constexpr double kDegToRad = M_PI / 180.0;
  for (int i = 0; i < kHdl32eLasers; ++i) {
    const LaserCorrection& l = calibration.lasers[i];
    LaserTable& t = lasers_[i];
    t.cos_vert = static_cast<float>(std::cos(l.vertical_deg * kDegToRad));
    t.sin_vert = static_cast<float>(std::sin(l.vertical_deg * kDegToRad));
    t.cos_rot = static_cast<float>(std::cos(l.rotational_deg * kDegToRad));
    t.sin_rot = static_cast<float>(std::sin(l.rotational_deg * kDegToRad));
    t.vert_offset = static_cast<float>(l.vertical_offset_m);
    t.horiz_offset = static_cast<float>(l.horizontal_offset_m);
    t.distance_correction = static_cast<float>(l.distance_m);
    t.ring = calibration.ring[i];
    t.rotated = l.rotational_deg != 0.0 || l.horizontal_offset_m != 0.0;
  }
  for (int j = 0; j < kHdl32eLasers; ++j) {
    laser_time_[j] = static_cast<float>(j * kLaserSpacingUs * 1e-6);
  }
  packet_points_.resize(kBlocksPerPacket * kHdl32eLasers);
  cos_azimuth_ = Azimuths().cos.data();
  sin_azimuth_ = Azimuths().sin.data();
}

DecodedPacket::Status PacketDecoder::Decode(std::span<const uint8_t> packet,
                                            std::vector<msgs::Point>* points, DecodedPacket* info) {
  using Status = DecodedPacket::Status;
  ++stats_.packets;
  info->num_firings = 0;
  if (packet.size() != kPacketBytes) {
    ++stats_.bad_size;
    return info->status = Status::kBadSize;
  }
  const uint8_t* p = packet.data();
  uint8_t mode = p[1204];
  const uint8_t product = p[1205];
  if (mode == 0 && product == 0 && config_.accept_unset_factory_bytes) {
    mode = static_cast<uint8_t>(ReturnMode::kStrongest);
  } else if (product != kProductHdl32e) {
    ++stats_.foreign_model;
    return info->status = Status::kForeignModel;
  } else if (mode < 0x37 || mode > 0x39) {
    ++stats_.bad_return_mode;
    return info->status = Status::kBadReturnMode;
  }
  ++stats_.decoded;
  info->status = Status::kDecoded;
  info->mode = static_cast<ReturnMode>(mode);
  info->timestamp_us = Le32(p + 1200);
  const bool dual = info->mode == ReturnMode::kDual;
  const int blocks_per_firing = dual ? 2 : 1;
  const int firings = kBlocksPerPacket / blocks_per_firing;
  info->num_firings = firings;
  info->first_firing_offset_us = (firings - 1) * kFiringCycleUs + 31 * kLaserSpacingUs;

  // Azimuth of each firing: that of its first valid block; -1 if none is valid.
  std::array<int, kBlocksPerPacket> block_azimuth{};
  std::array<int, kBlocksPerPacket> firing_azimuth{};
  int valid_blocks = 0;
  for (int b = 0; b < kBlocksPerPacket; ++b) {
    const uint8_t* block = p + b * kBlockBytes;
    const uint16_t azimuth = Le16(block + 2);
    const bool valid = Le16(block) == kBlockFlag && azimuth < kAzimuthSteps;
    valid_blocks += valid;
    if (!valid) ++stats_.bad_blocks;
    block_azimuth[b] = valid ? azimuth : -1;
  }
  if (valid_blocks == 0) {  // no azimuth to place anything at
    info->num_firings = 0;
    return Status::kDecoded;
  }
  for (int f = 0; f < firings; ++f) {
    firing_azimuth[f] = block_azimuth[f * blocks_per_firing];
    if (dual && firing_azimuth[f] < 0) firing_azimuth[f] = block_azimuth[f * 2 + 1];
  }

  // The packet's points are written to packet_points_ without branching on whether a
  // slot is kept (≈40% of the slots of a real scan are empty or gated, in no pattern a
  // branch predictor learns), then appended in one copy.
  const size_t start = points->size();
  msgs::Point* const buffer = packet_points_.data();
  size_t n = 0;
  const float min_range = static_cast<float>(config_.min_range);
  const float max_range = static_cast<float>(config_.max_range);
  for (int f = 0; f < firings; ++f) {
    DecodedPacket::Firing& firing = info->firings[f];
    firing.first_point = static_cast<uint32_t>(start + n);
    firing.time = static_cast<float>(f * kFiringCycleUs * 1e-6);
    if (firing_azimuth[f] < 0) {
      // No valid block: the firing keeps an azimuth interpolated from the last one so
      // that the assembler sees a monotone sequence.
      firing.azimuth =
          f > 0
              ? static_cast<uint16_t>((info->firings[f - 1].azimuth + last_delta_) % kAzimuthSteps)
              : 0;
      if (f == 0) {
        for (int g = 1; g < firings; ++g) {
          if (firing_azimuth[g] >= 0) {
            firing.azimuth = static_cast<uint16_t>(
                (firing_azimuth[g] + kAzimuthSteps - (g * last_delta_) % kAzimuthSteps) %
                kAzimuthSteps);
            break;
          }
        }
      }
      continue;
    }
    firing.azimuth = static_cast<uint16_t>(firing_azimuth[f]);
    // The step to the next valid firing, per firing: the azimuth is sampled once per
    // cycle and the lasers fire across it, so each laser's azimuth is interpolated
    // (laser j fires j × 1.152 µs = j/40 of a cycle after the first).
    uint16_t delta = last_delta_;
    for (int g = f + 1; g < firings; ++g) {
      if (firing_azimuth[g] < 0) continue;
      const uint16_t d = AzimuthDistance(static_cast<uint16_t>(firing_azimuth[f]),
                                         static_cast<uint16_t>(firing_azimuth[g])) /
                         static_cast<uint16_t>(g - f);
      if (d <= kMaxAzimuthStep) {
        delta = d;
        last_delta_ = d;
      }
      break;
    }
    for (int k = 0; k < blocks_per_firing; ++k) {
      const int b = f * blocks_per_firing + k;
      if (block_azimuth[b] < 0) continue;
      if (dual && config_.dual_returns == DualReturns::kLast && k == 1) continue;
      if (dual && config_.dual_returns == DualReturns::kStrongest && k == 0) continue;
      const uint8_t* block = p + b * kBlockBytes;
      const uint8_t* twin = (dual && k == 1 && block_azimuth[b - 1] >= 0 &&
                             config_.dual_returns == DualReturns::kBoth)
                                ? p + (b - 1) * kBlockBytes
                                : nullptr;
      const int azimuth0 = block_azimuth[b];
      const float firing_time = static_cast<float>(f * kFiringCycleUs * 1e-6);
      for (int j = 0; j < kHdl32eLasers; ++j) {
        const uint8_t* slot = block + 4 + j * 3;
        const uint16_t raw = Le16(slot);
        const LaserTable& l = lasers_[j];
        const float range = raw * static_cast<float>(kDistanceUnitM) + l.distance_correction;
        const bool echo = raw != 0;
        const bool in_gate = range >= min_range && range <= max_range;
        // A dual-return twin equal to the first echo is the same echo twice.
        const bool repeat = twin != nullptr && Le16(twin + 4 + j * 3) == raw;
        stats_.no_return += !echo;
        stats_.gated += echo && !in_gate && !repeat;
        // azimuth0 < 36000 and the step below one firing's: one conditional subtract
        // instead of a modulo.
        int azimuth = azimuth0 + (delta * j + 20) / 40;
        azimuth -= azimuth >= kAzimuthSteps ? kAzimuthSteps : 0;
        float cos_a = cos_azimuth_[azimuth];
        float sin_a = sin_azimuth_[azimuth];
        if (l.rotated) {  // angle a - rot: cos(a - r) and sin(a - r)
          const float c = cos_a * l.cos_rot + sin_a * l.sin_rot;
          const float s = sin_a * l.cos_rot - cos_a * l.sin_rot;
          cos_a = c;
          sin_a = s;
        }
        // Appendix C: the beam leaves vert_offset above and horiz_offset beside the
        // axis; xy is the range projected on the horizontal plane.
        const float xy = range * l.cos_vert - l.vert_offset * l.sin_vert;
        msgs::Point& q = buffer[n];
        q.x = xy * cos_a + l.horiz_offset * sin_a;
        q.y = -xy * sin_a + l.horiz_offset * cos_a;
        q.z = range * l.sin_vert + l.vert_offset * l.cos_vert;
        q.intensity = slot[2];
        q.time = firing_time + laser_time_[j];
        q.ring = l.ring;
        q.label = 0;
        n += echo && in_gate && !repeat;
      }
    }
  }
  points->insert(points->end(), buffer, buffer + n);
  stats_.points += n;
  return Status::kDecoded;
}

// ---- RevolutionAssembler ------------------------------------------------------------------

RevolutionAssembler::RevolutionAssembler(const AssemblerConfig& config,
                                         const DecoderConfig& decoder,
                                         const Calibration& calibration)
    : config_(config), decoder_(decoder, calibration) {
  if (const std::string e = Validate(config); !e.empty()) throw std::invalid_argument(e);
  cut_ = static_cast<uint16_t>(std::lround(config.cut_azimuth_deg * 100.0) % kAzimuthSteps);
  current_.cloud.points.reserve(kTypicalRevolutionPoints);
}

int64_t RevolutionAssembler::SensorStampNs(uint32_t timestamp_us, int64_t receive_stamp_ns) {
  if (!hour_base_) {
    // The hour that puts the sensor time nearest to the receive time: a packet stamped
    // 59:59.9 and received at 00:00.1 of the next hour belongs to the earlier hour.
    const int64_t receive = std::clamp<int64_t>(receive_stamp_ns, 0, int64_t{1} << 62);
    int64_t base = receive / kHourNs * kHourNs;
    const int64_t candidate = base + int64_t{timestamp_us} * 1000;
    if (candidate - receive > kHourNs / 2) base -= kHourNs;
    if (receive - candidate > kHourNs / 2) base += kHourNs;
    hour_base_ = base;
  } else if (last_timestamp_us_ &&
             timestamp_us<*last_timestamp_us_&& * last_timestamp_us_ - timestamp_us>
                     kMicrosPerHour /
                 2) {
    *hour_base_ += kHourNs;  // the µs counter wrapped at the top of the hour
  }
  last_timestamp_us_ = timestamp_us;
  return *hour_base_ + int64_t{timestamp_us} * 1000;
}

void RevolutionAssembler::Finish(bool partial, std::vector<Revolution>* done) {
  if (!has_current_) return;
  has_current_ = false;
  DecoderStats& stats = decoder_.stats_;
  if (partial) {
    ++stats.partial_revolutions;
    if (!config_.emit_partial) {
      current_.cloud.points.clear();
      current_.packets = 0;
      return;
    }
    ++stats.partial_emitted;
  } else {
    ++stats.revolutions;
  }
  const size_t size = current_.cloud.points.size();
  current_.partial = partial;
  current_.cloud.header.stamp_ns = current_stamp_ns_;
  current_.cloud.header.frame_id = config_.frame_id;
  current_.cloud.header.seq = seq_++;
  done->push_back(std::move(current_));
  current_ = Revolution{};
  current_.cloud.points.reserve(std::max(size + size / 8, kTypicalRevolutionPoints));
}

void RevolutionAssembler::Add(std::span<const uint8_t> packet, int64_t receive_stamp_ns,
                              std::vector<Revolution>* done) {
  // Points are decoded straight into the revolution in progress (no copy); the packet
  // that straddles a cut, or follows a time jump, has its tail moved into the next one.
  // `out` keeps naming current_.cloud.points across Finish, which refills current_.
  std::vector<msgs::Point>& out = current_.cloud.points;
  const size_t base = out.size();
  DecodedPacket info;
  if (decoder_.Decode(packet, &out, &info) != DecodedPacket::Status::kDecoded) return;
  const size_t decoded_end = out.size();
  size_t offset = 0;  // decoder index i is now at out[i - offset]
  auto move_tail_to_next = [&](size_t from, bool partial) {
    scratch_.assign(out.begin() + static_cast<std::ptrdiff_t>(from), out.end());
    out.resize(from);
    Finish(partial, done);
    out.insert(out.end(), scratch_.begin(), scratch_.end());
    offset += from;
  };

  DecoderStats& stats = decoder_.stats_;
  const int64_t first_firing_ns =
      SensorStampNs(info.timestamp_us, receive_stamp_ns) -
      static_cast<int64_t>(std::llround(info.first_firing_offset_us * 1000.0));
  if (last_azimuth_) {
    const bool backwards = first_firing_ns < last_stamp_ns_;
    const bool gap =
        first_firing_ns - last_stamp_ns_ > static_cast<int64_t>(config_.max_gap_s * 1e9);
    if (backwards || gap) {
      // The revolution in progress cannot be completed: its points would not be in
      // time order, or a stretch of the turn is missing.
      ++(backwards ? stats.time_backwards : stats.time_gaps);
      move_tail_to_next(base, true);
      last_azimuth_.reset();
    }
  }
  last_stamp_ns_ = first_firing_ns;
  bool counted = false;
  for (int f = 0; f < info.num_firings; ++f) {
    const DecodedPacket::Firing& firing = info.firings[f];
    const uint16_t azimuth = firing.azimuth;
    bool crossed = false;
    if (last_azimuth_) {
      // The cut is crossed when the distance from the cut angle wraps: it drops by more
      // than half a turn (a small drop is encoder jitter, not a new turn).
      const uint16_t before = AzimuthDistance(cut_, *last_azimuth_);
      const uint16_t now = AzimuthDistance(cut_, azimuth);
      crossed = now < before && before - now > kAzimuthSteps / 2;
    }
    last_azimuth_ = azimuth;
    if (crossed) move_tail_to_next(firing.first_point - offset, !current_from_cut_);
    if (!has_current_) {
      has_current_ = true;
      current_from_cut_ = crossed;
      current_stamp_ns_ = first_firing_ns + static_cast<int64_t>(std::llround(firing.time * 1e9));
      counted = false;
    }
    if (!counted) {
      ++current_.packets;
      counted = true;
    }
    // Point times: from the packet's first firing to from the revolution's stamp.
    const float shift = static_cast<float>((first_firing_ns - current_stamp_ns_) * 1e-9);
    const size_t begin = firing.first_point - offset;
    const size_t end =
        (f + 1 < info.num_firings ? info.firings[f + 1].first_point : decoded_end) - offset;
    for (size_t i = begin; i < end; ++i) out[i].time += shift;
  }
}

std::optional<Revolution> RevolutionAssembler::Flush() {
  std::vector<Revolution> done;
  Finish(true, &done);
  last_azimuth_.reset();
  if (done.empty()) return std::nullopt;
  return std::move(done.front());
}

}  // namespace navgraph::velodyne
