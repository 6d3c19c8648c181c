// The HDL-32E decoder and revolution assembler: the golden test on the real capture
// (counts argued from the data README, the ground plane, rings, times, azimuth order),
// then synthetic packets for geometry, timing and every kind of bad input.

#include "velodyne/hdl32e.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <set>

#include "net/pcap_file.hpp"
#include "packet_builder.hpp"

namespace navgraph::velodyne {
namespace {

using testing::kCapture;
using testing::MakePacket;
using testing::PacketSpec;
using testing::SetDistance;

constexpr double kDeg = M_PI / 180.0;

// Azimuth of a point, clockwise from x [deg, 0..360).
double AzimuthDeg(const msgs::Point& p) {
  double a = std::atan2(-p.y, p.x) / kDeg;
  return a < 0 ? a + 360 : a;
}

bool Finite(const msgs::Point& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.time) &&
         std::isfinite(p.intensity);
}

struct Replay {
  std::vector<Revolution> revolutions;
  DecoderStats stats;
};

Replay ReplayCapture(AssemblerConfig config, DecoderConfig decoder = {}) {
  const auto datagrams = net::ReadUdpDatagrams(kCapture, {.destination_port = 2368});
  RevolutionAssembler assembler(config, decoder);
  Replay r;
  for (const auto& d : datagrams) assembler.Add(d.payload, d.stamp_ns, &r.revolutions);
  if (auto last = assembler.Flush()) r.revolutions.push_back(std::move(*last));
  r.stats = assembler.stats();
  return r;
}

// Least-squares plane z = a x + b y + c through the points, refined twice on the points
// within 0.15 m of the previous fit (the curb, a car and the mount are outliers).
Eigen::Vector3d FitGroundPlane(const std::vector<msgs::Point>& points) {
  std::vector<Eigen::Vector3d> candidates;
  for (const auto& p : points) {
    const double r = std::hypot(p.x, p.y);
    if (r > 3 && r < 25 && p.z < -1.5 && p.z > -3.5) candidates.emplace_back(p.x, p.y, p.z);
  }
  Eigen::Vector3d abc(0, 0, -2.3);
  double tolerance = 1.0;
  for (int iteration = 0; iteration < 4; ++iteration) {
    Eigen::MatrixXd A(candidates.size(), 3);
    Eigen::VectorXd z(candidates.size());
    Eigen::Index n = 0;
    for (const auto& c : candidates) {
      if (std::abs(c.z() - (abc[0] * c.x() + abc[1] * c.y() + abc[2])) > tolerance) continue;
      A.row(n) << c.x(), c.y(), 1.0;
      z[n++] = c.z();
    }
    EXPECT_GT(n, 1000) << "too few ground candidates";
    abc = A.topRows(n).colPivHouseholderQr().solve(z.head(n));
    tolerance = iteration == 0 ? 0.3 : 0.15;
  }
  return abc;
}

// ---- the real capture --------------------------------------------------------------------

TEST(Hdl32eGolden, CountsMatchTheDataReadme) {
  const Replay r = ReplayCapture({.emit_partial = true});
  const DecoderStats& s = r.stats;
  EXPECT_EQ(s.packets, 500u);
  EXPECT_EQ(s.decoded, 500u);
  EXPECT_EQ(s.bad_size + s.foreign_model + s.bad_return_mode + s.bad_blocks, 0u);
  // README: of the 192,000 return slots (500 × 12 × 32), 146,705 hold a return.
  EXPECT_EQ(s.no_return, 192'000u - 146'705u);
  EXPECT_EQ(s.points + s.gated, 146'705u);
  // ... and ≈21.6% of them lie under 1 m: "≈21.6%" read as 21.55%..21.65% bounds the
  // points beyond 1 m to 146,705 × (1 − 0.2165 .. 0.2155) = 114,943 .. 115,090.
  EXPECT_GE(s.points, 114'943u);
  EXPECT_LE(s.points, 115'090u);
  // 0.276 s ≈ 2.7 turns: two whole revolutions and the partial ones at either end.
  EXPECT_EQ(s.revolutions, 2u);
  EXPECT_EQ(s.partial_revolutions, 2u);
  ASSERT_EQ(r.revolutions.size(), 4u);
  EXPECT_TRUE(r.revolutions.front().partial);
  EXPECT_FALSE(r.revolutions[1].partial);
  EXPECT_FALSE(r.revolutions[2].partial);
  EXPECT_TRUE(r.revolutions.back().partial);
  size_t total = 0;
  for (const auto& rev : r.revolutions) total += rev.cloud.points.size();
  EXPECT_EQ(total, s.points);  // nothing lost between the decoder and the clouds
}

TEST(Hdl32eGolden, PartialRevolutionsAreDroppedByDefault) {
  const Replay r = ReplayCapture({});
  ASSERT_EQ(r.revolutions.size(), 2u);
  EXPECT_EQ(r.stats.partial_revolutions, 2u);
  EXPECT_EQ(r.stats.partial_emitted, 0u);
  for (const auto& rev : r.revolutions) {
    EXPECT_FALSE(rev.partial);
    // This unit spins at ≈9 Hz: ≈200 packets of 12 firings per turn.
    EXPECT_GT(rev.packets, 170u);
    EXPECT_LT(rev.packets, 230u);
    EXPECT_GT(rev.cloud.points.size(), 35'000u);
    EXPECT_EQ(rev.cloud.header.frame_id, "velodyne");
  }
  EXPECT_EQ(r.revolutions[0].cloud.header.seq + 1, r.revolutions[1].cloud.header.seq);
}

// The lasers that report at least one echo anywhere in the capture, read straight from
// the packet bytes (laser j's distance at bytes 4 + 3j of every block).
std::set<int> LasersWithEchoes() {
  std::set<int> lasers;
  for (const auto& d : net::ReadUdpDatagrams(kCapture)) {
    for (int b = 0; b < 12; ++b) {
      for (int j = 0; j < 32; ++j) {
        const uint8_t* slot = d.payload.data() + b * 100 + 4 + j * 3;
        if ((slot[0] | slot[1]) != 0) lasers.insert(j);
      }
    }
  }
  return lasers;
}

TEST(Hdl32eGolden, RevolutionsAreWholeOrderedTurnsOfAllRings) {
  const Replay r = ReplayCapture({});
  ASSERT_EQ(r.revolutions.size(), 2u);
  // Every laser with echoes shows up as its ring. (In this capture laser 11, -2.67°,
  // never reports an echo: 31 lasers do.)
  const Calibration calibration = Hdl32eCalibration();
  std::set<uint16_t> expected_rings;
  for (const int laser : LasersWithEchoes()) expected_rings.insert(calibration.ring[laser]);
  EXPECT_GE(expected_rings.size(), 31u);
  int64_t previous_stamp = 0;
  float previous_duration = 0;
  for (const auto& rev : r.revolutions) {
    const auto& points = rev.cloud.points;
    std::set<uint16_t> rings;
    float max_time = 0;
    double previous_azimuth = 0;
    size_t out_of_order = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      const msgs::Point& p = points[i];
      ASSERT_TRUE(Finite(p)) << "point " << i;
      rings.insert(p.ring);
      ASSERT_GE(p.time, 0.f);
      if (i > 0) {
        ASSERT_GE(p.time, points[i - 1].time) << "point " << i;
      }
      max_time = std::max(max_time, p.time);
      EXPECT_LE(p.intensity, 255.f);
      const double range = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      ASSERT_GE(range, 1.0 - 1e-4);
      // The cut is at 0°: within a turn the azimuth rises from 0 to 360 (the last
      // lasers of the last firing fire just past the cut: unwrapped beyond 360). atan2 of
      // the float coordinates is exact to ≈0.001°.
      double azimuth = AzimuthDeg(p);
      if (previous_azimuth > 300 && azimuth < 60) azimuth += 360;
      if (azimuth + 0.01 < previous_azimuth) ++out_of_order;
      previous_azimuth = std::max(previous_azimuth, azimuth);
    }
    EXPECT_EQ(out_of_order, 0u);
    EXPECT_EQ(rings, expected_rings);
    EXPECT_LT(AzimuthDeg(points.front()), 1.0);
    EXPECT_GT(previous_azimuth, 359.0);
    EXPECT_LT(previous_azimuth, 360.5);
    // A turn at 5-20 Hz; the next turn starts one firing cycle after this one's last.
    EXPECT_GT(max_time, 0.05f);
    EXPECT_LT(max_time, 0.2f);
    EXPECT_GT(rev.cloud.header.stamp_ns, previous_stamp);
    if (previous_stamp != 0) {
      EXPECT_NEAR((rev.cloud.header.stamp_ns - previous_stamp) * 1e-9, previous_duration, 1e-4);
    }
    previous_stamp = rev.cloud.header.stamp_ns;
    previous_duration = max_time;
  }
}

// The data README puts the ground "near z = -2.3 m". This decoder fits -1.97 m with a
// 1.9° tilt (the lowest laser, -30.67°, meets the road 3.4-3.9 m out, i.e. z = -1.87 to
// -2.2 m depending on azimuth); an independent decode of the bytes with the manual's
// formulas gives the same heights. The test holds the fit to the README's figure within
// 0.4 m and to a level plane; see drivers/README.md.
TEST(Hdl32eGolden, GroundPlaneLiesNearMinus2Point3MetresAndIsLevel) {
  const Replay r = ReplayCapture({});
  ASSERT_EQ(r.revolutions.size(), 2u);
  for (const auto& rev : r.revolutions) {
    const Eigen::Vector3d abc = FitGroundPlane(rev.cloud.points);
    const double tilt_deg = std::atan(std::hypot(abc[0], abc[1])) / kDeg;
    EXPECT_NEAR(abc[2], -2.3, 0.4) << "plane z = " << abc.transpose();
    EXPECT_LT(tilt_deg, 3.0);
  }
}

TEST(Hdl32eGolden, StampsAreSensorTimeInTheCapturesHour) {
  const auto datagrams = net::ReadUdpDatagrams(kCapture);
  const Replay r = ReplayCapture({});
  // The capture's record times and the packets' µs-past-the-hour clock agree on the
  // hour, so the revolution stamps fall inside the capture's span (± a turn).
  const int64_t first = datagrams.front().stamp_ns, last = datagrams.back().stamp_ns;
  for (const auto& rev : r.revolutions) {
    EXPECT_GT(rev.cloud.header.stamp_ns, first - 3'600'000'000'000 / 2);
    EXPECT_LT(rev.cloud.header.stamp_ns, last + 3'600'000'000'000 / 2);
  }
}

// ---- synthetic packets -------------------------------------------------------------------

struct Decoded {
  std::vector<msgs::Point> points;
  DecodedPacket info;
  DecodedPacket::Status status;
};

Decoded DecodeOne(const std::vector<uint8_t>& packet, PacketDecoder& decoder) {
  Decoded d;
  d.status = decoder.Decode(packet, &d.points, &d.info);
  return d;
}

TEST(PacketDecoder, PlacesAReturnInTheSensorFrame) {
  PacketDecoder decoder;
  auto packet = MakePacket({.first_azimuth = 9000, .step = 0, .distance = 5000});  // 90°, 10 m
  const Decoded d = DecodeOne(packet, decoder);
  ASSERT_EQ(d.status, DecodedPacket::Status::kDecoded);
  ASSERT_EQ(d.points.size(), 12u * 32u);
  const msgs::Point& p = d.points[0];  // block 0, laser 0: -30.67°
  const double e = -30.67 * kDeg;
  // Clockwise azimuth: 90° is to the right, -y.
  EXPECT_NEAR(p.x, 0.0, 1e-5);
  EXPECT_NEAR(p.y, -10.0 * std::cos(e), 1e-4);
  EXPECT_NEAR(p.z, 10.0 * std::sin(e), 1e-4);
  EXPECT_EQ(p.ring, 0);
  EXPECT_EQ(d.points[31].ring, 31);  // laser 31, +10.67°
  EXPECT_EQ(d.points[1].ring, 16);   // laser 1, -9.33°
  EXPECT_EQ(d.points[5].intensity, 5.f);
}

TEST(PacketDecoder, TimesFollowTheFiringSequence) {
  PacketDecoder decoder;
  const Decoded d = DecodeOne(MakePacket({}), decoder);
  ASSERT_EQ(d.points.size(), 384u);
  for (int b = 0; b < 12; ++b) {
    for (int j = 0; j < 32; ++j) {
      EXPECT_NEAR(d.points[b * 32 + j].time, (b * 46.08 + j * 1.152) * 1e-6, 1e-9);
    }
  }
  // App. E: the stamp is the last firing; the first is 542.592 µs before it.
  EXPECT_DOUBLE_EQ(d.info.first_firing_offset_us, 542.592);
  EXPECT_EQ(d.info.timestamp_us, 1'000'000u);
  EXPECT_EQ(d.info.num_firings, 12);
}

TEST(PacketDecoder, InterpolatesTheAzimuthAcrossAFiringAndTheWrap) {
  PacketDecoder decoder;
  // Blocks at 359.00°, 359.20°, ... across 0°: each laser's azimuth advances by j/40 of
  // the 0.20° step.
  const Decoded d = DecodeOne(MakePacket({.first_azimuth = 35900, .step = 20}), decoder);
  ASSERT_EQ(d.points.size(), 384u);
  for (int b = 0; b < 12; ++b) {
    for (int j = 0; j < 32; ++j) {
      const double expected = std::fmod(359.0 + 0.2 * b + 0.2 * j / 40.0, 360.0);
      double diff = AzimuthDeg(d.points[b * 32 + j]) - expected;
      diff -= 360.0 * std::round(diff / 360.0);
      EXPECT_NEAR(diff, 0.0, 0.006) << "block " << b << " laser " << j;
    }
  }
}

TEST(PacketDecoder, RejectsWrongSizes) {
  PacketDecoder decoder;
  std::vector<msgs::Point> points;
  DecodedPacket info;
  for (const size_t size : {size_t{0}, size_t{512}, size_t{1205}, size_t{1207}, size_t{1248}}) {
    auto packet = MakePacket({});
    packet.resize(size, 0);
    EXPECT_EQ(decoder.Decode(packet, &points, &info), DecodedPacket::Status::kBadSize);
  }
  EXPECT_TRUE(points.empty());
  EXPECT_EQ(decoder.stats().bad_size, 5u);
  EXPECT_EQ(decoder.stats().decoded, 0u);
}

TEST(PacketDecoder, CountsAVlp16PacketAsForeignAndDecodesNothing) {
  PacketDecoder decoder;
  const Decoded d = DecodeOne(MakePacket({.product = 0x22}), decoder);
  EXPECT_EQ(d.status, DecodedPacket::Status::kForeignModel);
  EXPECT_TRUE(d.points.empty());
  EXPECT_EQ(decoder.stats().foreign_model, 1u);
}

TEST(PacketDecoder, UnsetFactoryBytesAreForeignUnlessAccepted) {
  PacketDecoder strict;
  EXPECT_EQ(DecodeOne(MakePacket({.return_mode = 0, .product = 0}), strict).status,
            DecodedPacket::Status::kForeignModel);
  PacketDecoder lenient({.accept_unset_factory_bytes = true});
  const Decoded d = DecodeOne(MakePacket({.return_mode = 0, .product = 0}), lenient);
  EXPECT_EQ(d.status, DecodedPacket::Status::kDecoded);
  EXPECT_EQ(d.points.size(), 384u);
}

TEST(PacketDecoder, CountsAnUnknownReturnMode) {
  PacketDecoder decoder;
  const Decoded d = DecodeOne(MakePacket({.return_mode = 0x3a}), decoder);
  EXPECT_EQ(d.status, DecodedPacket::Status::kBadReturnMode);
  EXPECT_TRUE(d.points.empty());
  EXPECT_EQ(decoder.stats().bad_return_mode, 1u);
}

TEST(PacketDecoder, LastReturnModeDecodesLikeStrongest) {
  PacketDecoder decoder;
  const Decoded last = DecodeOne(MakePacket({.return_mode = 0x38}), decoder);
  const Decoded strongest = DecodeOne(MakePacket({.return_mode = 0x37}), decoder);
  ASSERT_EQ(last.points.size(), strongest.points.size());
  EXPECT_EQ(last.info.mode, ReturnMode::kLast);
}

TEST(PacketDecoder, RejectsOnlyTheBlocksWithABadFlag) {
  PacketDecoder decoder;
  auto packet = MakePacket({});
  packet[3 * 100] = 0xFF;
  packet[3 * 100 + 1] = 0xDD;  // the HDL-64E lower-block flag
  packet[7 * 100 + 2] = 0xFF;  // azimuth 0xFF?? >= 36000
  packet[7 * 100 + 3] = 0xFF;
  const Decoded d = DecodeOne(packet, decoder);
  EXPECT_EQ(d.status, DecodedPacket::Status::kDecoded);
  EXPECT_EQ(d.points.size(), 10u * 32u);
  EXPECT_EQ(decoder.stats().bad_blocks, 2u);
  for (const auto& p : d.points) EXPECT_NE(p.time, static_cast<float>(3 * 46.08e-6));
}

TEST(PacketDecoder, SkipsZeroRangesAndGatesNearAndFar) {
  PacketDecoder decoder({.min_range = 1.0, .max_range = 50.0});
  auto packet = MakePacket({.distance = 5000});
  SetDistance(&packet, 0, 0, 0);      // no return
  SetDistance(&packet, 0, 1, 0);      // no return
  SetDistance(&packet, 1, 0, 400);    // 0.8 m: the vehicle
  SetDistance(&packet, 2, 0, 30000);  // 60 m: beyond max_range
  SetDistance(&packet, 3, 0, 500);    // exactly 1 m: kept
  const Decoded d = DecodeOne(packet, decoder);
  EXPECT_EQ(d.points.size(), 384u - 4u);
  EXPECT_EQ(decoder.stats().no_return, 2u);
  EXPECT_EQ(decoder.stats().gated, 2u);
  EXPECT_EQ(decoder.stats().points, 380u);
}

TEST(PacketDecoder, DualReturnDecodesBothEchoesOnce) {
  auto packet = MakePacket({.first_azimuth = 100, .step = 16, .return_mode = 0x39});
  for (int b = 1; b < 12; b += 2) {  // second block of each pair: another echo on lasers 0..9
    for (int j = 0; j < 10; ++j) SetDistance(&packet, b, j, 6000);
  }
  struct Case {
    DualReturns keep;
    size_t points;
  };
  for (const Case& c : {Case{DualReturns::kBoth, 6 * 32 + 6 * 10}, Case{DualReturns::kLast, 6 * 32},
                        Case{DualReturns::kStrongest, 6 * 32}}) {
    PacketDecoder decoder({.dual_returns = c.keep});
    const Decoded d = DecodeOne(packet, decoder);
    ASSERT_EQ(d.status, DecodedPacket::Status::kDecoded);
    EXPECT_EQ(d.points.size(), c.points);
    EXPECT_EQ(d.info.num_firings, 6);
    // Pairs share a firing cycle: the last point fires 5 × 46.08 + 31 × 1.152 µs in.
    float max_time = 0;
    for (const auto& p : d.points) max_time = std::max(max_time, p.time);
    EXPECT_NEAR(max_time, (5 * 46.08 + 31 * 1.152) * 1e-6, 1e-9);
  }
}

TEST(PacketDecoder, RandomPayloadsNeverYieldNonFinitePoints) {
  Calibration calibration = Hdl32eCalibration();
  calibration.lasers[4].rotational_deg = -3.5;
  calibration.lasers[4].horizontal_offset_m = 0.026;
  calibration.lasers[9].vertical_offset_m = 0.2;
  calibration.lasers[9].distance_m = 0.1;
  PacketDecoder decoder({.min_range = 0.0}, calibration);
  std::mt19937 rng(7);
  std::vector<msgs::Point> points;
  for (int i = 0; i < 2000; ++i) {
    auto packet = MakePacket({});
    for (size_t k = 0; k < 1200; ++k) {
      if (k % 100 >= 2) packet[k] = static_cast<uint8_t>(rng());  // keep most flags
    }
    DecodedPacket info;
    decoder.Decode(packet, &points, &info);
  }
  ASSERT_GT(points.size(), 100'000u);
  for (const auto& p : points) {
    ASSERT_TRUE(Finite(p));
    ASSERT_LE(std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z), 131.2f);
  }
}

TEST(DecoderConfig, DefaultsAreValidAndBadValuesAreNamed) {
  EXPECT_EQ(Validate(DecoderConfig{}), "");
  EXPECT_EQ(Validate(AssemblerConfig{}), "");
  EXPECT_THAT(Validate(DecoderConfig{.min_range = 5, .max_range = 2}),
              ::testing::HasSubstr("max_range = 2. Violated constraint: max_range > min_range"));
  EXPECT_THAT(Validate(AssemblerConfig{.cut_azimuth_deg = 360}),
              ::testing::HasSubstr("cut_azimuth_deg = 360"));
  EXPECT_THROW(PacketDecoder({.min_range = -1}), std::invalid_argument);
}

// ---- the assembler on a synthetic spin -------------------------------------------------

// Packets of a sensor spinning 0.16° per firing cycle: a turn is 2250 cycles = 187.5
// packets = 0.10368 s.
class Spin {
 public:
  explicit Spin(uint16_t start_azimuth = 0, uint32_t start_us = 1'000'000)
      : azimuth_(start_azimuth), us_(start_us) {}
  std::vector<uint8_t> Next() {
    auto p = MakePacket({.first_azimuth = azimuth_, .step = 16, .timestamp_us = us_});
    azimuth_ = static_cast<uint16_t>((azimuth_ + 12 * 16) % 36000);
    us_ = (us_ + 553) % kMicrosPerHour;  // 12 × 46.08 µs, rounded to the µs clock
    return p;
  }
  uint32_t us() const { return us_; }
  void set_us(uint32_t us) { us_ = us; }

 private:
  uint16_t azimuth_;
  uint32_t us_;
};

constexpr int64_t kHourStart = 1'700'000'000'000'000'000 / 3'600'000'000'000 * 3'600'000'000'000;

TEST(RevolutionAssembler, CutsWholeTurnsAtTheCutAngle) {
  for (const double cut : {0.0, 180.0, 93.5}) {
    RevolutionAssembler assembler({.cut_azimuth_deg = cut, .emit_partial = true}, {});
    Spin spin(1000);
    std::vector<Revolution> done;
    constexpr int kPackets = 800;
    for (int i = 0; i < kPackets; ++i)
      assembler.Add(spin.Next(), kHourStart + 1'000'000'000, &done);
    if (auto last = assembler.Flush()) done.push_back(std::move(*last));
    // The spin covers (10°, 10° + 800 × 12 × 0.16°]; each cut angle inside ends a piece.
    int crossings = 0;
    for (double a = cut; a <= 10.0 + kPackets * 12 * 0.16; a += 360) crossings += a > 10.0;
    ASSERT_EQ(done.size(), static_cast<size_t>(crossings + 1)) << "cut " << cut;
    EXPECT_TRUE(done.front().partial);
    EXPECT_TRUE(done.back().partial);
    for (size_t k = 1; k + 1 < done.size(); ++k) {
      const auto& points = done[k].cloud.points;
      EXPECT_FALSE(done[k].partial);
      EXPECT_EQ(points.size(), 2250u * 32u) << "cut " << cut;  // every firing of one turn
      EXPECT_NEAR(AzimuthDeg(points.front()), cut, 0.2);
      EXPECT_NEAR(points.back().time, 0.10368, 1e-3);
      const int64_t period = done[k].cloud.header.stamp_ns - done[k - 1].cloud.header.stamp_ns;
      if (k > 1) {
        EXPECT_NEAR(period * 1e-9, 0.10368, 1e-4);
      }
    }
    EXPECT_EQ(assembler.stats().revolutions, static_cast<uint64_t>(crossings - 1));
    EXPECT_EQ(assembler.stats().partial_revolutions, 2u);
  }
}

TEST(RevolutionAssembler, StampIsTheFirstFiringInSensorTime) {
  RevolutionAssembler assembler({.emit_partial = true}, {});
  std::vector<Revolution> done;
  // One packet 12 minutes into the hour, received a little later.
  assembler.Add(MakePacket({.timestamp_us = 720'000'000}), kHourStart + 720'000'300'000, &done);
  const auto r = assembler.Flush();
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->cloud.header.stamp_ns, kHourStart + 720'000'000'000 - 542'592);
  EXPECT_TRUE(r->partial);
}

TEST(RevolutionAssembler, PacketFromTheEndOfTheHourReceivedAfterItKeepsItsHour) {
  RevolutionAssembler assembler({.emit_partial = true}, {});
  std::vector<Revolution> done;
  assembler.Add(MakePacket({.timestamp_us = kMicrosPerHour - 100}), kHourStart + 200'000, &done);
  const auto r = assembler.Flush();
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->cloud.header.stamp_ns, kHourStart - 100'000 - 542'592);
}

TEST(RevolutionAssembler, TopOfTheHourRolloverKeepsTimeMovingForward) {
  RevolutionAssembler assembler({.emit_partial = true}, {});
  Spin spin(0, kMicrosPerHour - 150'000);  // the counter wraps 0.15 s in
  std::vector<Revolution> done;
  for (int i = 0; i < 600; ++i) assembler.Add(spin.Next(), kHourStart, &done);
  if (auto last = assembler.Flush()) done.push_back(std::move(*last));
  EXPECT_EQ(assembler.stats().time_backwards, 0u);
  EXPECT_EQ(assembler.stats().time_gaps, 0u);
  EXPECT_EQ(assembler.stats().revolutions, 2u);
  for (size_t k = 1; k < done.size(); ++k) {
    EXPECT_GT(done[k].cloud.header.stamp_ns, done[k - 1].cloud.header.stamp_ns);
  }
  // The first stamp lies before the top of the hour, the last after it.
  EXPECT_LT(done.front().cloud.header.stamp_ns, kHourStart);
  EXPECT_GT(done.back().cloud.header.stamp_ns, kHourStart);
}

TEST(RevolutionAssembler, TimeGoingBackwardsIsCountedAndEndsTheTurnAsPartial) {
  RevolutionAssembler assembler({.emit_partial = true}, {});
  Spin spin(1000);
  std::vector<Revolution> done;
  for (int i = 0; i < 300; ++i) assembler.Add(spin.Next(), kHourStart, &done);
  spin.set_us(spin.us() - 50'000);  // the clock jumps 50 ms back
  for (int i = 0; i < 300; ++i) assembler.Add(spin.Next(), kHourStart, &done);
  if (auto last = assembler.Flush()) done.push_back(std::move(*last));
  EXPECT_EQ(assembler.stats().time_backwards, 1u);
  for (const auto& r : done) {
    for (const auto& p : r.cloud.points) ASSERT_GE(p.time, 0.f);  // never negative
  }
  // 10° -> 586° before the jump: partial to 360°, partial to the jump; 586° -> 1162°
  // after it: partial to 720°, full to 1080°, partial to the end.
  EXPECT_EQ(assembler.stats().revolutions, 1u);
  EXPECT_EQ(assembler.stats().partial_revolutions, 4u);
}

TEST(RevolutionAssembler, AGapEndsTheTurnAsPartial) {
  RevolutionAssembler assembler({.max_gap_s = 0.05}, {});
  Spin spin(1000);
  std::vector<Revolution> done;
  for (int i = 0; i < 500; ++i) assembler.Add(spin.Next(), kHourStart, &done);  // to 970°
  spin.set_us(spin.us() + 200'000);  // 0.2 s without packets
  for (int i = 0; i < 10; ++i) assembler.Add(spin.Next(), kHourStart, &done);
  EXPECT_EQ(assembler.stats().time_gaps, 1u);
  EXPECT_EQ(done.size(), 1u);  // the one full turn before the gap (360° -> 720°)
  EXPECT_EQ(assembler.stats().partial_revolutions, 2u);  // before 360°, and 720° -> the gap
}

TEST(RevolutionAssembler, BadPacketsInTheStreamAreSkipped) {
  RevolutionAssembler reference({}, {});
  RevolutionAssembler noisy({}, {});
  Spin spin(0);
  std::vector<Revolution> a, b;
  for (int i = 0; i < 500; ++i) {
    const auto packet = spin.Next();
    reference.Add(packet, kHourStart, &a);
    noisy.Add(packet, kHourStart, &b);
    noisy.Add(std::vector<uint8_t>(512, 0xAA), kHourStart, &b);  // a position packet
    noisy.Add(MakePacket({.product = 0x22}), kHourStart, &b);    // a VLP-16 on the LAN
    noisy.Add(std::vector<uint8_t>(packet.begin(), packet.begin() + 600), kHourStart, &b);
  }
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].cloud.points.size(), b[k].cloud.points.size());
    EXPECT_EQ(a[k].cloud.header.stamp_ns, b[k].cloud.header.stamp_ns);
  }
  EXPECT_EQ(noisy.stats().bad_size, 1000u);
  EXPECT_EQ(noisy.stats().foreign_model, 500u);
}

// A packet whose every block is bad has no azimuth: it must neither add points nor end
// a revolution (its firings are not placed at 0°).
TEST(RevolutionAssembler, APacketOfBadBlocksDoesNotCutTheTurn) {
  RevolutionAssembler reference({}, {});
  RevolutionAssembler noisy({}, {});
  Spin spin(27000);
  std::vector<Revolution> a, b;
  auto garbage = MakePacket({});
  for (int k = 0; k < 12; ++k) garbage[k * 100] = 0;  // flag 0xEE00
  for (int i = 0; i < 600; ++i) {
    const auto packet = spin.Next();
    reference.Add(packet, kHourStart, &a);
    noisy.Add(packet, kHourStart, &b);
    if (i % 10 == 0) {
      garbage[1200] = packet[1200];  // same clock: no time jump either
      garbage[1201] = packet[1201];
      garbage[1202] = packet[1202];
      garbage[1203] = packet[1203];
      noisy.Add(garbage, kHourStart, &b);
    }
  }
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 2u);
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].cloud.points.size(), b[k].cloud.points.size());
    EXPECT_EQ(a[k].cloud.header.stamp_ns, b[k].cloud.header.stamp_ns);
  }
  EXPECT_EQ(noisy.stats().bad_blocks, 60u * 12u);
  EXPECT_EQ(noisy.stats().points, reference.stats().points);
}

}  // namespace
}  // namespace navgraph::velodyne
