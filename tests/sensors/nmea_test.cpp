// navgraph::nmea on published example sentences (expected values worked out by hand
// below each one), the GGA+RMC merge, stamps, and every kind of bad input.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "nmea/decoder.hpp"
#include "nmea/sentence.hpp"

namespace navgraph::nmea {
namespace {

using ::testing::HasSubstr;
using Status = msgs::GnssFix::Status;

// The classic examples of the NMEA 0183 tutorials and gpsd's "NMEA Revealed":
// 12:35:19 UTC, 48 deg 07.038' N, 11 deg 31.000' E, GPS fix, 8 satellites, HDOP 0.9,
// 545.4 m above MSL, geoid 46.9 m above the ellipsoid; 22.4 knots at 84.4 deg true,
// 23 March 1994.
constexpr const char* kGga = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47";
constexpr const char* kRmc = "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A";
// A second pair (western and 3-digit-precision fields): 09:27:50 UTC on 28 May 2011.
constexpr const char* kGga2 =
    "$GPGGA,092750.000,5321.6802,N,00630.3372,W,1,8,1.03,61.7,M,55.2,M,,*76";
constexpr const char* kRmc2 =
    "$GPRMC,092750.000,A,5321.6802,N,00630.3372,W,0.02,31.66,280511,,,A*43";

// An independent checksum, so that tests can build sentences (a changed talker).
std::string WithChecksum(const std::string& body) {
  unsigned sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  char hex[3];
  std::snprintf(hex, sizeof hex, "%02X", sum);
  return "$" + body + "*" + hex;
}

TEST(SentenceTest, ChecksumOfTheTextbookGga) {
  const std::string s = kGga;
  EXPECT_EQ(Checksum(s.substr(1, s.find('*') - 1)), 0x47);
}

TEST(SentenceTest, GgaFieldsOfTheTextbookExample) {
  const ParseOutcome r = ParseSentence(kGga);
  ASSERT_TRUE(r.sentence) << r.error;
  EXPECT_EQ(r.sentence->talker, "GP");
  ASSERT_EQ(r.sentence->kind, SentenceKind::kGga);
  const Gga& g = r.sentence->gga;
  EXPECT_EQ(*g.time_ms, (12 * 3600 + 35 * 60 + 19) * 1000);
  EXPECT_NEAR(*g.latitude, 48 + 7.038 / 60, 1e-12);  // 48.1173
  EXPECT_NEAR(*g.longitude, 11 + 31.0 / 60, 1e-12);  // 11.51667
  EXPECT_EQ(g.quality, 1);
  EXPECT_EQ(*g.satellites, 8);
  EXPECT_DOUBLE_EQ(*g.hdop, 0.9);
  EXPECT_DOUBLE_EQ(*g.altitude_msl, 545.4);
  EXPECT_DOUBLE_EQ(*g.geoid_separation, 46.9);
}

TEST(SentenceTest, RmcFieldsOfTheTextbookExample) {
  const ParseOutcome r = ParseSentence(kRmc);
  ASSERT_TRUE(r.sentence) << r.error;
  ASSERT_EQ(r.sentence->kind, SentenceKind::kRmc);
  const Rmc& m = r.sentence->rmc;
  EXPECT_TRUE(m.active);
  EXPECT_NEAR(*m.speed_mps, 22.4 * 1852.0 / 3600.0, 1e-12);  // 11.5236 m/s
  EXPECT_DOUBLE_EQ(*m.course_deg, 84.4);
  // 1970-01-01 .. 1994-01-01: 24 years with 6 leap days (72 76 80 84 88 92) = 8766 days,
  // + 31 (January) + 28 (February) + 22 = 8847.
  EXPECT_EQ(*m.date_days, 8847);
  EXPECT_EQ(m.mode, 0);  // NMEA 2.0 sentence: no mode field
}

TEST(SentenceTest, WesternLongitudeIsNegativeAndModeIsRead) {
  const ParseOutcome r = ParseSentence(kRmc2);
  ASSERT_TRUE(r.sentence) << r.error;
  EXPECT_NEAR(*r.sentence->rmc.latitude, 53 + 21.6802 / 60, 1e-12);
  EXPECT_NEAR(*r.sentence->rmc.longitude, -(6 + 30.3372 / 60), 1e-12);
  EXPECT_EQ(r.sentence->rmc.mode, 'A');
  EXPECT_EQ(*r.sentence->rmc.time_ms, (9 * 3600 + 27 * 60 + 50) * 1000);
}

TEST(SentenceTest, AnyTalkerIsAccepted) {
  for (const char* talker : {"GN", "GL", "GA", "GB"}) {
    const ParseOutcome r =
        ParseSentence(WithChecksum(std::string(talker) +
                                   "GGA,092725.00,4717.11399,N,00833.91590,E,1,08,1.01,499.6,M,"
                                   "48.0,M,,"));
    ASSERT_TRUE(r.sentence) << talker << ": " << r.error;
    EXPECT_EQ(r.sentence->talker, talker);
    EXPECT_EQ(r.sentence->kind, SentenceKind::kGga);
    EXPECT_NEAR(*r.sentence->gga.latitude, 47 + 17.11399 / 60, 1e-12);
  }
}

TEST(SentenceTest, OtherSentencesAreRecognisedNotParsed) {
  for (const char* s : {"$GPGSV,3,1,11,03,03,111,00,04,15,270,00,06,01,010,00,13,06,292,00*74",
                        "$GPGSA,A,3,04,05,,09,12,,,24,,,,,2.5,1.3,2.1*39",
                        "$GPVTG,054.7,T,034.4,M,005.5,N,010.2,K*48"}) {
    const ParseOutcome r = ParseSentence(s);
    ASSERT_TRUE(r.sentence) << s << ": " << r.error;
    EXPECT_EQ(r.sentence->kind, SentenceKind::kOther);
  }
}

TEST(SentenceTest, DaysFromCivilKnownDates) {
  EXPECT_EQ(DaysFromCivil(1970, 1, 1), 0);
  EXPECT_EQ(DaysFromCivil(2000, 3, 1), 11017);  // 30 years (7 leap days) + Jan + Feb(29)
  EXPECT_EQ(DaysFromCivil(1969, 12, 31), -1);
}

struct BadCase {
  std::string line;
  std::string error;
};

class BadSentenceTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadSentenceTest, IsRejectedWithAReason) {
  const ParseOutcome r = ParseSentence(GetParam().line);
  EXPECT_FALSE(r.sentence);
  EXPECT_THAT(r.error, HasSubstr(GetParam().error));
}

INSTANTIATE_TEST_SUITE_P(
    All, BadSentenceTest,
    ::testing::Values(
        // kGga with its last data byte changed: the checksum no longer matches.
        BadCase{"$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*46",
                "bad checksum: the sentence says 46, its bytes give 47"},
        BadCase{"$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,",
                "missing checksum"},
        BadCase{"$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*4",
                "not two hex digits"},
        // Truncated mid-sentence (a receiver reset), with a valid checksum of what is left.
        BadCase{WithChecksum("GPGGA,123519,4807.038,N"), "GGA has 3 fields, expected 14"},
        BadCase{WithChecksum("GPRMC,123519,A,4807.038,N"), "RMC has 4 fields"},
        BadCase{WithChecksum("GPGGA,123519,9107.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
                "latitude) '9107.038': beyond 90 deg"},
        BadCase{WithChecksum("GPGGA,123519,4807.038,N,18131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
                "longitude) '18131.000': beyond 180 deg"},
        BadCase{WithChecksum("GPGGA,123519,4867.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
                "minutes >= 60"},
        BadCase{WithChecksum("GPGGA,123519,4807.038,X,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
                "expected N or S"},
        BadCase{WithChecksum("GPGGA,123519,4807.038,N,,,1,08,0.9,545.4,M,46.9,M,,"),
                "only one of latitude and longitude"},
        BadCase{WithChecksum("GPGGA,253519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"),
                "not a time of day"},
        BadCase{WithChecksum("GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,5x5.4,M,46.9,M,,"),
                "(altitude) '5x5.4': not a number"},
        BadCase{WithChecksum("GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,300294,,"),
                "not a calendar date"},
        BadCase{WithChecksum("GPRMC,123519,Q,4807.038,N,01131.000,E,022.4,084.4,230394,,"),
                "expected A or V"},
        BadCase{std::string("$GPGGA,1235\x01\xff,4807.038"),
                "non-printable byte 0x01 at column 12"},
        BadCase{"GPGGA,123519,4807.038,N", "does not start with '$'"},
        BadCase{WithChecksum("GPGGAX,1"), "not talker + 3-letter type"}));

TEST(SentenceTest, MissingChecksumCanBeAccepted) {
  ParserConfig config;
  config.require_checksum = false;
  const ParseOutcome r =
      ParseSentence("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,", config);
  ASSERT_TRUE(r.sentence) << r.error;
  // A wrong one is still an error.
  EXPECT_FALSE(
      ParseSentence("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*00", config)
          .sentence);
}

// ---- the decoder ------------------------------------------------------------------

struct Fed {
  std::vector<msgs::GnssFix> fixes;
  std::vector<Issue> issues;
};

Fed FeedAll(Decoder& d, const std::vector<std::string>& lines, bool flush = true) {
  Fed f;
  uint64_t n = 0;
  for (const auto& l : lines) {
    ++n;
    if (auto issue = d.Feed(l, n, 1000 * static_cast<int64_t>(n), f.fixes)) {
      f.issues.push_back(*issue);
    }
  }
  if (flush) d.Flush(f.fixes);
  return f;
}

constexpr int64_t kTextbookUtcNs = (8847LL * 86400 + 12 * 3600 + 35 * 60 + 19) * 1'000'000'000LL;

TEST(DecoderTest, MergesGgaAndRmcOfOneEpoch) {
  for (const bool rmc_first : {false, true}) {
    Decoder d;
    // Two epochs, so the second shows the merge once both kinds are known.
    const std::string gga_b =
        WithChecksum("GPGGA,123520,4807.038,N,01131.000,E,2,09,1.1,545.4,M,46.9,M,,");
    const std::string rmc_b =
        WithChecksum("GPRMC,123520,A,4807.038,N,01131.000,E,010.0,090.0,230394,003.1,W");
    const std::vector<std::string> lines = rmc_first
                                               ? std::vector<std::string>{kRmc, kGga, rmc_b, gga_b}
                                               : std::vector<std::string>{kGga, kRmc, gga_b, rmc_b};
    const Fed f = FeedAll(d, lines);
    EXPECT_TRUE(f.issues.empty());
    // The first epoch goes out on its first sentence (the decoder does not yet know the
    // stream also carries the other kind); the second is merged.
    ASSERT_EQ(f.fixes.size(), 2u);
    EXPECT_EQ(d.stats().late, 1u);
    const msgs::GnssFix& fix = f.fixes[1];
    EXPECT_EQ(fix.status, Status::kDifferential);  // from GGA quality 2
    EXPECT_EQ(fix.satellites, 9);
    EXPECT_DOUBLE_EQ(fix.hdop, 1.1);
    EXPECT_NEAR(fix.altitude, 545.4 + 46.9, 1e-9);  // ellipsoidal = MSL + N
    ASSERT_TRUE(fix.has_velocity);
    EXPECT_NEAR(fix.speed, 10.0 * 1852.0 / 3600.0, 1e-12);
    EXPECT_DOUBLE_EQ(fix.course, 90.0);
    EXPECT_EQ(fix.header.stamp_ns, kTextbookUtcNs + 1'000'000'000);
    EXPECT_EQ(fix.header.frame_id, "gnss");
    EXPECT_EQ(fix.header.seq, 1u);
  }
}

TEST(DecoderTest, GgaOnlyStreamEmitsOnEachGgaStampedOnReceiptUntilADate) {
  Decoder d;
  Fed f = FeedAll(d, {kGga, kGga2}, /*flush=*/false);
  // No date seen: receive times (1000 * line number in FeedAll).
  ASSERT_EQ(f.fixes.size(), 2u);
  EXPECT_EQ(f.fixes[0].header.stamp_ns, 1000);
  EXPECT_EQ(f.fixes[1].header.stamp_ns, 2000);
  EXPECT_EQ(d.stats().receive_stamps, 2u);
  EXPECT_NEAR(f.fixes[1].longitude, -(6 + 30.3372 / 60), 1e-12);
  EXPECT_FALSE(f.fixes[1].has_velocity);
}

TEST(DecoderTest, GgaTakesTheDateOfTheLatestRmcAcrossMidnight) {
  Decoder d;
  const std::string rmc = WithChecksum("GPRMC,235959,A,4807.038,N,01131.000,E,0,0,311299,,");
  const std::string gga = WithChecksum("GPGGA,000001,4807.038,N,01131.000,E,1,08,0.9,1,M,0,M,,");
  Fed f = FeedAll(d, {rmc, gga});
  ASSERT_EQ(f.fixes.size(), 2u);
  // 2000-01-01 00:00:01 UTC = 946684801 s.
  EXPECT_EQ(f.fixes[1].header.stamp_ns, 946'684'801LL * 1'000'000'000LL);
}

TEST(DecoderTest, ReceiveStampsWhenConfigured) {
  Decoder d(DecoderConfig{true, StampSource::kReceive, "antenna"});
  Fed f = FeedAll(d, {kRmc, kRmc2});
  ASSERT_EQ(f.fixes.size(), 2u);
  EXPECT_EQ(f.fixes[0].header.stamp_ns, 1000);
  EXPECT_EQ(f.fixes[1].header.stamp_ns, 2000);
  EXPECT_EQ(f.fixes[1].header.frame_id, "antenna");
  // RMC alone: position and velocity, unknown altitude.
  EXPECT_EQ(f.fixes[1].status, Status::kFix);
  EXPECT_TRUE(std::isnan(f.fixes[1].altitude));
  EXPECT_NEAR(f.fixes[1].speed, 0.02 * 1852.0 / 3600.0, 1e-12);
}

TEST(DecoderTest, EmptyFieldsAreANoFixNotAnError) {
  Decoder d;
  // u-blox output before the first fix, and an RMC with status V.
  Fed f = FeedAll(
      d, {"$GPGGA,,,,,,0,00,99.99,,,,,,*48", WithChecksum("GPRMC,123520,V,,,,,,,230394,,")});
  EXPECT_TRUE(f.issues.empty());
  ASSERT_EQ(f.fixes.size(), 2u);
  for (const auto& fix : f.fixes) {
    EXPECT_EQ(fix.status, Status::kNoFix);
    EXPECT_TRUE(std::isnan(fix.latitude));
    EXPECT_TRUE(std::isnan(fix.longitude));
    EXPECT_FALSE(fix.has_velocity);
  }
  EXPECT_EQ(d.stats().no_fix, 2u);
}

TEST(DecoderTest, BadLinesAreIssuesWithTheirLineNumberAndTheRestIsKept) {
  Decoder d;
  const std::string overlong_garbage = "\x7f\x80garbage";
  Fed f = FeedAll(d, {
                         "$GPGSV,3,1,11,03,03,111,00,04,15,270,00,06,01,010,00,13,06,292,00*74",
                         "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*48",
                         overlong_garbage,
                         WithChecksum("GPGGA,123519,4807.038,N"),
                         kGga2,
                         "$PGRME,15.0,M,45.0,M,25.0,M*1C",
                     });
  ASSERT_EQ(f.issues.size(), 3u);
  EXPECT_EQ(f.issues[0].line, 2u);
  EXPECT_THAT(f.issues[0].message, HasSubstr("bad checksum"));
  EXPECT_EQ(f.issues[1].line, 3u);
  EXPECT_THAT(f.issues[1].message, HasSubstr("non-printable byte 0x7F at column 1"));
  EXPECT_EQ(f.issues[2].line, 4u);
  EXPECT_THAT(f.issues[2].message, HasSubstr("truncated"));
  ASSERT_EQ(f.fixes.size(), 1u);  // kGga2 survives
  EXPECT_EQ(f.fixes[0].satellites, 8);
  EXPECT_EQ(d.stats().rejected, 3u);
  EXPECT_EQ(d.stats().skipped.at("GSV"), 1u);
  EXPECT_EQ(d.stats().skipped.at("PGRME"), 1u);
}

TEST(DecoderTest, QualityMapsToStatus) {
  const std::vector<std::pair<int, Status>> cases = {
      {0, Status::kNoFix}, {1, Status::kFix},   {2, Status::kDifferential},
      {3, Status::kFix},   {4, Status::kRtk},   {5, Status::kDifferential},
      {6, Status::kNoFix}, {8, Status::kNoFix}, {9, Status::kDifferential}};
  for (const auto& [quality, status] : cases) {
    Decoder d;
    std::vector<msgs::GnssFix> out;
    const auto issue = d.Feed(WithChecksum("GPGGA,123519,4807.038,N,01131.000,E," +
                                           std::to_string(quality) + ",08,0.9,545.4,M,46.9,M,,"),
                              1, 0, out);
    ASSERT_FALSE(issue) << issue->message;
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].status, status) << "quality " << quality;
  }
}

}  // namespace
}  // namespace navgraph::nmea
