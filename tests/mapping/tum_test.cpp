// TUM trajectory files: round trip, exact stamps, and errors naming file:line.
#include "io/tum.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace navgraph::io {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path Temp(const std::string& name) {
  return fs::path(::testing::TempDir()) / (name + "_" + std::to_string(getpid()));
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseTum(text, "t.tum");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Tum, RoundTripKeepsStampsExactlyAndPosesToMicrometres) {
  std::vector<TrajectoryPoint> poses;
  for (int i = 0; i < 50; ++i) {
    TrajectoryPoint p;
    p.stamp_ns = 1780304400'000000000LL + i * 10'000'001LL;  // odd ns survive
    p.position = Eigen::Vector3d(0.1 * i, -3.25 + i, 1.5);
    p.orientation =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.07 * i, Eigen::Vector3d(1, 2, 3).normalized()));
    poses.push_back(p);
  }
  const fs::path f = Temp("tum_round_trip.tum");
  WriteTum(f, poses, "a comment\nof two lines");
  const auto back = ReadTum(f);
  ASSERT_EQ(back.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(back[i].stamp_ns, poses[i].stamp_ns);
    EXPECT_LT((back[i].position - poses[i].position).norm(), 1e-6);
    EXPECT_LT(back[i].orientation.angularDistance(poses[i].orientation), 1e-8);
  }
  EXPECT_FALSE(fs::exists(f.string() + ".tmp"));
  fs::remove(f);
}

TEST(Tum, FormatMatchesTheSimulatorsLines) {
  EXPECT_EQ(FormatTumLine(1780304400'010000000LL, Eigen::Vector3d(1, 2, 0),
                          Eigen::Quaterniond::Identity()),
            "1780304400.010000000 1.000000 2.000000 0.000000 0.000000000 0.000000000 "
            "0.000000000 1.000000000\n");
  EXPECT_EQ(FormatTumLine(-500'000'000LL, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity())
                .substr(0, 12),
            "-0.500000000");
}

TEST(Tum, ParsesCommentsBlanksCommasShortStampsAndNormalises) {
  const auto t = ParseTum(
      "# header\n\n1.5 1 2 3 0 0 0 2\r\n2,4,5,6,0,0,0,1\n3.000000000123 0 0 0 0 0 1 0\n"
      "4e0 0 0 0 0 0 0 1\n",
      "x");
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t[0].stamp_ns, 1'500'000'000LL);
  EXPECT_DOUBLE_EQ(t[0].orientation.w(), 1.0);  // normalised from 2
  EXPECT_EQ(t[1].stamp_ns, 2'000'000'000LL);
  EXPECT_DOUBLE_EQ(t[1].position.z(), 6.0);
  EXPECT_EQ(t[2].stamp_ns, 3'000'000'000LL);  // digits past ns rounded
  EXPECT_EQ(t[3].stamp_ns, 4'000'000'000LL);
}

TEST(Tum, MalformedLinesNameFileAndLine) {
  EXPECT_THAT(ErrorOf("# c\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n"),
              HasSubstr("t.tum:3: expected 8 fields"));
  EXPECT_THAT(ErrorOf("1 0 0 zero 0 0 0 1\n"), HasSubstr("t.tum:1: tz 'zero' is not a number"));
  EXPECT_THAT(ErrorOf("abc 0 0 0 0 0 0 1\n"), HasSubstr("t.tum:1: timestamp 'abc'"));
  EXPECT_THAT(ErrorOf("1 0 0 nan 0 0 0 1\n"), HasSubstr("t.tum:1: tz = nan is not finite"));
  EXPECT_THAT(ErrorOf("1 0 0 0 0 0 0 0\n"), HasSubstr("t.tum:1: quaternion"));
  EXPECT_THAT(ErrorOf("2 0 0 0 0 0 0 1\n\n2 0 0 0 0 0 0 1\n"),
              HasSubstr("t.tum:3: timestamp 2 is not after"));
  EXPECT_THAT(ErrorOf("99999999999999 0 0 0 0 0 0 1\n"), HasSubstr("t.tum:1: timestamp"));
}

TEST(Tum, MissingFileAndUnwritablePathNameThePath) {
  try {
    ReadTum("/no/such/dir/x.tum");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/no/such/dir/x.tum: cannot read"));
  }
  try {
    WriteTum("/no/such/dir/x.tum", {});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/no/such/dir/x.tum: cannot create"));
  }
}

TEST(Tum, PoseConversionsAgree) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(1, 2, 3);
  const TrajectoryPoint t = TrajectoryPoint::FromPose(7, p);
  EXPECT_TRUE(t.pose().isApprox(p, 1e-12));
  EXPECT_DOUBLE_EQ(t.seconds(), 7e-9);
}

}  // namespace
}  // namespace navgraph::io
