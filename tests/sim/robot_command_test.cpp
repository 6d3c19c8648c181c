// The planner's $CMD line protocol.

#include <gtest/gtest.h>

#include <string>

#include "sim/robot/command.hpp"

namespace navgraph::sim {
namespace {

TEST(Command, RoundTrip) {
  for (const StampedCommand c :
       {StampedCommand{0, {0.0, 0.0}}, StampedCommand{1500000, {1.2, -0.05}},
        StampedCommand{1797210557000000, {0.1 + 0.2, 1.0 / 3.0}}}) {
    const std::string line = FormatCommand(c);
    EXPECT_EQ(line.substr(line.size() - 2), "\r\n");
    std::string error;
    const auto parsed = ParseCommand(line, &error, /*require_checksum=*/true);
    ASSERT_TRUE(parsed) << error;
    EXPECT_EQ(parsed->stamp_us, c.stamp_us);
    EXPECT_EQ(parsed->command.speed, c.command.speed);  // %.17g: bit for bit
    EXPECT_EQ(parsed->command.curvature, c.command.curvature);
  }
  EXPECT_EQ(FormatCommand(StampedCommand{1500000, {1.25, -0.5}}), "$CMD,1500000,1.25,-0.5*4C\r\n");
}

TEST(Command, ChecksumIsOptionalUnlessRequired) {
  std::string error;
  const auto plain = ParseCommand("$CMD,10,0.5,0", &error);
  ASSERT_TRUE(plain) << error;
  EXPECT_EQ(plain->stamp_us, 10);
  EXPECT_EQ(plain->command.speed, 0.5);
  EXPECT_FALSE(ParseCommand("$CMD,10,0.5,0", &error, true));
  EXPECT_EQ(error, "missing checksum '*hh'");
  EXPECT_TRUE(ParseCommand("$CMD,1500000,1.25,-0.5*4c", &error, true)) << error;  // lower case
}

TEST(Command, ErrorsSayWhatIsWrong) {
  const auto error_of = [](std::string_view line) {
    std::string error;
    EXPECT_FALSE(ParseCommand(line, &error)) << line;
    return error;
  };
  EXPECT_EQ(error_of("CMD,1,2,3"), "not a command (does not start with '$')");
  EXPECT_EQ(error_of("$CMD,1500000,1.25,-0.5*00"),
            "bad checksum: the line says 00, its bytes give 4C");
  EXPECT_EQ(error_of("$ODOM,1,2,3"), "unknown record type 'ODOM' (expected CMD)");
  EXPECT_EQ(error_of("$CMD,1,2"), "CMD has 2 fields, expected 3");
  EXPECT_EQ(error_of("$CMD,1,2,3,4"), "CMD has 4 fields, expected 3");
  EXPECT_EQ(error_of("$CMD,1.5,2,3"), "CMD field 1 (stamp_us) '1.5': not an integer");
  EXPECT_EQ(error_of("$CMD,-1,2,3"), "CMD field 1 (stamp_us) '-1': negative");
  EXPECT_EQ(error_of("$CMD,1,fast,3"), "CMD field 2 (speed) 'fast': not a finite number");
  EXPECT_EQ(error_of("$CMD,1,2,nan"), "CMD field 3 (curvature) 'nan': not a finite number");
  EXPECT_EQ(error_of("$CMD,1,,3"), "CMD field 2 (speed) '': empty");
  EXPECT_EQ(error_of("$CMD,1,2,3\x01"), "non-printable byte 0x01 at column 11");
  EXPECT_FALSE(ParseCommand("", nullptr));  // no error wanted: no crash either
  EXPECT_THROW(FormatCommand(StampedCommand{-1, {0, 0}}), std::invalid_argument);
}

}  // namespace
}  // namespace navgraph::sim
