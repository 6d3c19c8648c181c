// navgraph::odometry: the wheel/IMU line protocol, tick unwrapping across counter
// wrap-around, speeds, time going backwards and bad lines.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "odometry/decoders.hpp"
#include "odometry/protocol.hpp"

namespace navgraph::odometry {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;

std::string WithChecksum(const std::string& body) {
  unsigned sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  char hex[3];
  std::snprintf(hex, sizeof hex, "%02X", sum);
  return "$" + body + "*" + hex;
}

TEST(ProtocolTest, ParsesEveryRecordType) {
  RecordOutcome r = ParseRecord("$ODOM,1700000000,1024,-2048");
  ASSERT_TRUE(r.record) << r.error;
  EXPECT_EQ(r.record->type, RecordType::kOdom);
  EXPECT_EQ(r.record->stamp_us, 1700000000);
  EXPECT_EQ(r.record->left_ticks, 1024);
  EXPECT_EQ(r.record->right_ticks, -2048);

  r = ParseRecord(WithChecksum("WSPD,10,0.5,-0.25"));
  ASSERT_TRUE(r.record) << r.error;
  EXPECT_DOUBLE_EQ(r.record->left_mps, 0.5);
  EXPECT_DOUBLE_EQ(r.record->right_mps, -0.25);

  r = ParseRecord("$GYRO,20,0.0125");
  ASSERT_TRUE(r.record) << r.error;
  EXPECT_DOUBLE_EQ(r.record->angular_velocity[2], 0.0125);

  r = ParseRecord("$IMU,30,0.1,0.2,0.3,0.01,-0.02,9.81");
  ASSERT_TRUE(r.record) << r.error;
  EXPECT_DOUBLE_EQ(r.record->angular_velocity[1], 0.2);
  EXPECT_DOUBLE_EQ(r.record->linear_acceleration[2], 9.81);
  EXPECT_FALSE(r.record->orientation);

  r = ParseRecord("$IMU,30,0,0,0,0,0,9.81,0.7071068,0,0,0.7071068");
  ASSERT_TRUE(r.record) << r.error;
  ASSERT_TRUE(r.record->orientation);
  EXPECT_DOUBLE_EQ((*r.record->orientation)[3], 0.7071068);
}

TEST(ProtocolTest, FormatRoundTrips) {
  Record rec;
  rec.type = RecordType::kImu;
  rec.stamp_us = 123456789;
  rec.angular_velocity = {0.1, -0.2, 0.3};
  rec.linear_acceleration = {1e-3, 2.5, 9.80665};
  rec.orientation = std::array<double, 4>{1, 0, 0, 0};
  const std::string line = FormatRecord(rec);
  const RecordOutcome back = ParseRecord(line, /*require_checksum=*/true);
  ASSERT_TRUE(back.record) << line << ": " << back.error;
  EXPECT_EQ(back.record->angular_velocity, rec.angular_velocity);
  EXPECT_EQ(back.record->linear_acceleration, rec.linear_acceleration);
  EXPECT_EQ(back.record->orientation, rec.orientation);
}

struct BadCase {
  std::string line;
  std::string error;
};
class BadRecordTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadRecordTest, IsRejectedWithAReason) {
  const RecordOutcome r = ParseRecord(GetParam().line);
  EXPECT_FALSE(r.record);
  EXPECT_THAT(r.error, HasSubstr(GetParam().error));
}

INSTANTIATE_TEST_SUITE_P(
    All, BadRecordTest,
    ::testing::Values(BadCase{"$ODOM,10,1,2*00", "bad checksum"},
                      BadCase{"$ODOM,10,1,2*G1", "not two hex digits"},
                      BadCase{"$ODOM,10,1", "ODOM has 2 fields, expected 3"},
                      BadCase{"$IMU,10,1,2,3,4,5,6,7", "IMU has 8 fields, expected 7 or 11"},
                      BadCase{"$ODOM,10,1.5,2", "(left_ticks) '1.5': not an integer"},
                      BadCase{"$ODOM,-10,1,2", "(stamp_us) '-10': negative"},
                      BadCase{"$ODOM,,1,2", "(stamp_us) '': empty"},
                      BadCase{"$WSPD,10,nan,0", "(left_mps) 'nan': not a finite number"},
                      BadCase{"$IMU,1,0,0,0,0,0,9.8,1,1,0,0", "orientation has norm 1.414214"},
                      BadCase{"$SPEED,1,2", "unknown record type 'SPEED'"},
                      BadCase{"ODOM,1,2,3", "does not start with '$'"},
                      BadCase{"$ODOM,1,2\t,3", "non-printable byte 0x09 at column 10"}));

TEST(ProtocolTest, TheDocumentedExamplesParse) {
  // docs/formats.md and protocol.hpp show these lines.
  for (const char* line :
       {"$ODOM,1700000000,1024,-2048*07", "$WSPD,1700010000,0.52,0.48", "$GYRO,1700010000,0.0125",
        "$IMU,1700010000,0.001,-0.002,0.0125,0.03,-0.01,9.806,1,0,0,0"}) {
    const RecordOutcome r = ParseRecord(line);
    EXPECT_TRUE(r.record) << line << ": " << r.error;
  }
}

TEST(ProtocolTest, ChecksumCanBeRequired) {
  EXPECT_THAT(ParseRecord("$GYRO,1,0", true).error, HasSubstr("missing checksum"));
  EXPECT_TRUE(ParseRecord(WithChecksum("GYRO,1,0"), true).record);
}

TEST(CounterStepTest, WrapsAroundInBothDirections) {
  EXPECT_EQ(CounterStep(10, 15, 32), 5);
  EXPECT_EQ(CounterStep(15, 10, 32), -5);
  EXPECT_EQ(CounterStep(0xFFFFFFF0u, 0x10u, 32), 0x20);   // forwards over the top
  EXPECT_EQ(CounterStep(0x10u, 0xFFFFFFF0u, 32), -0x20);  // backwards under zero
  EXPECT_EQ(CounterStep(65530, 4, 16), 10);
  // A signed counter's -1 after +1: two's complement in a 64-bit parse.
  EXPECT_EQ(CounterStep(1, static_cast<uint64_t>(int64_t{-1}), 16), -2);
  EXPECT_EQ(CounterStep(~uint64_t{0}, 1, 64), 2);
}

struct WheelRun {
  std::vector<msgs::WheelOdometry> out;
  std::vector<Issue> issues;
};

WheelRun FeedWheel(WheelDecoder& d, const std::vector<std::string>& lines) {
  WheelRun r;
  uint64_t n = 0;
  for (const auto& l : lines) {
    if (auto issue = d.Feed(l, ++n, 0, r.out)) r.issues.push_back(*issue);
  }
  return r;
}

TEST(WheelDecoderTest, SpeedsFromTickStepsAcrossA16BitWrap) {
  WheelConfig c;
  c.ticks_per_revolution = 1000;
  c.wheel_radius_left = 0.1;
  c.wheel_radius_right = 0.2;
  c.counter_bits = 16;
  WheelDecoder d(c);
  // 10 ms apart; left counts up over 65535, right counts down under 0.
  const WheelRun r =
      FeedWheel(d, {"$ODOM,1000000,65500,20", "$ODOM,1010000,64,65526", "$ODOM,1020000,164,65526"});
  ASSERT_TRUE(r.issues.empty());
  ASSERT_EQ(r.out.size(), 3u);
  EXPECT_EQ(r.out[0].left_speed, 0.0);  // no interval yet
  EXPECT_EQ(r.out[1].left_ticks, 65500 + 100);
  EXPECT_EQ(r.out[1].right_ticks, 20 - 30);
  // 100 ticks of 1000 per revolution in 10 ms: 0.1 rev * 2 pi * 0.1 m / 0.01 s.
  EXPECT_NEAR(r.out[1].left_speed, 0.1 * 2 * kPi * 0.1 / 0.01, 1e-9);
  EXPECT_NEAR(r.out[1].right_speed, -0.03 * 2 * kPi * 0.2 / 0.01, 1e-9);
  EXPECT_NEAR(r.out[2].right_speed, 0.0, 1e-12);
  EXPECT_EQ(r.out[2].header.stamp_ns, 1'020'000'000);
  EXPECT_EQ(r.out[2].header.seq, 2u);
}

TEST(WheelDecoderTest, TimeGoingBackwardsIsReportedAndTheNextSampleResumes) {
  WheelDecoder d;
  const WheelRun r =
      FeedWheel(d, {"$ODOM,2000,0,0", "$ODOM,3000,10,10", "$ODOM,2500,20,20", "$ODOM,3500,30,30"});
  ASSERT_EQ(r.issues.size(), 1u);
  EXPECT_EQ(r.issues[0].line, 3u);
  EXPECT_THAT(r.issues[0].message, HasSubstr("stamp 2500 us is not after 3000 us of line 2"));
  ASSERT_EQ(r.out.size(), 3u);
  // The rejected sample is the new reference: 10 ticks in 1 ms, counts continuous.
  EXPECT_EQ(r.out[2].left_ticks, 30);
  const double expected = 10.0 / 4096 * 2 * kPi * 0.15 / 1e-3;
  EXPECT_NEAR(r.out[2].left_speed, expected, 1e-9);
  EXPECT_EQ(d.stats().time_backwards, 1u);
}

TEST(WheelDecoderTest, TicksBeyondTheCounterWidthAreRejected) {
  WheelConfig c;
  c.counter_bits = 16;
  WheelDecoder d(c);
  const WheelRun r = FeedWheel(d, {"$ODOM,1,65536,0", "$ODOM,2,5,5"});
  ASSERT_EQ(r.issues.size(), 1u);
  EXPECT_THAT(r.issues[0].message, HasSubstr("do not fit a 16-bit counter"));
  EXPECT_EQ(r.out.size(), 1u);
}

TEST(WheelDecoderTest, SpeedLinesAndOtherSensorsLines) {
  WheelDecoder d;
  const WheelRun r = FeedWheel(d, {"$WSPD,100,1.0,1.2", "$GYRO,150,0.1", "$WSPD,200,0.9,1.1"});
  ASSERT_TRUE(r.issues.empty());
  ASSERT_EQ(r.out.size(), 2u);
  EXPECT_DOUBLE_EQ(r.out[1].right_speed, 1.1);
  EXPECT_EQ(d.stats().skipped, 1u);
}

TEST(WheelConfigTest, DefaultIsValidAndBadFieldsAreNamed) {
  EXPECT_EQ(Validate(WheelConfig{}), "");
  WheelConfig c;
  c.counter_bits = 1;
  EXPECT_THAT(Validate(c), HasSubstr("counter_bits = 1"));
  c = {};
  c.wheel_radius_left = 0;
  EXPECT_THAT(Validate(c), HasSubstr("wheel_radius_left"));
}

TEST(ImuDecoderTest, GyroAndImuSamples) {
  ImuDecoder d;
  std::vector<msgs::Imu> out;
  EXPECT_FALSE(d.Feed("$GYRO,100,0.5", 1, 0, out));
  EXPECT_FALSE(d.Feed("$IMU,200,0.1,0.2,0.3,0,0,9.81,0,1,0,0", 2, 0, out));
  const auto issue = d.Feed("$GYRO,150,0.5", 3, 0, out);
  ASSERT_TRUE(issue);
  EXPECT_THAT(issue->message, HasSubstr("time going backwards"));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].angular_velocity, (std::array<double, 3>{0, 0, 0.5}));
  EXPECT_FALSE(out[0].has_orientation);
  EXPECT_TRUE(out[1].has_orientation);
  EXPECT_EQ(out[1].orientation, (std::array<double, 4>{0, 1, 0, 0}));
  EXPECT_EQ(out[1].header.stamp_ns, 200'000);
  EXPECT_EQ(out[1].header.frame_id, "imu");
}

}  // namespace
}  // namespace navgraph::odometry
