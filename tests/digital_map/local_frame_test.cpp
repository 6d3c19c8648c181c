#include "digital_map/local_frame.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <utility>

namespace navgraph::digital_map {
namespace {

TEST(LocalFrame, OriginMapsToZeroAndNamesItsProjection) {
  const LocalFrame frame(43.7384, 7.4246);
  EXPECT_EQ(frame.projection(),
            "+proj=tmerc +lat_0=43.7384 +lon_0=7.4246 +k=1 +x_0=0 +y_0=0 +ellps=WGS84");
  EXPECT_DOUBLE_EQ(frame.latitude(), 43.7384);
  EXPECT_DOUBLE_EQ(frame.longitude(), 7.4246);
  const Eigen::Vector2d o = frame.Forward(43.7384, 7.4246);
  EXPECT_NEAR(o.x(), 0.0, 1e-9);
  EXPECT_NEAR(o.y(), 0.0, 1e-9);
}

TEST(LocalFrame, KnownDistances) {
  const LocalFrame frame(43.7384, 7.4246);
  // One thousandth of a degree of latitude at 43.7°N: the meridian arc is
  // 111132.95 - 559.82 cos 2φ + 1.175 cos 4φ m/deg ≈ 111.11 m (within 110.6–111.3 m).
  const Eigen::Vector2d north = frame.Forward(43.7394, 7.4246);
  EXPECT_NEAR(north.x(), 0.0, 1e-6);
  EXPECT_GT(north.y(), 110.6);
  EXPECT_LT(north.y(), 111.3);
  EXPECT_NEAR(north.y(), 111.11, 0.02);
  // And of longitude: π/180 · N cos φ with N the prime vertical radius ≈ 80.49 m.
  const Eigen::Vector2d east = frame.Forward(43.7384, 7.4256);
  const double phi = 43.7384 * M_PI / 180.0;
  const double e2 = 0.00669437999014;
  const double n = 6378137.0 / std::sqrt(1.0 - e2 * std::sin(phi) * std::sin(phi));
  EXPECT_NEAR(east.x(), n * std::cos(phi) * 0.001 * M_PI / 180.0, 0.01);
  EXPECT_NEAR(east.y(), 0.0, 0.01);  // the parallel curves away from the grid by ≈ mm
  // x east, y north.
  EXPECT_GT(frame.Forward(43.7384, 7.43).x(), 0.0);
  EXPECT_LT(frame.Forward(43.73, 7.4246).y(), 0.0);
}

TEST(LocalFrame, RoundTripBelowAMillimetreOverFiveKilometres) {
  const LocalFrame frame(43.7384, 7.4246);
  double worst = 0.0;
  for (double x = -5000.0; x <= 5000.0; x += 500.0) {
    for (double y = -5000.0; y <= 5000.0; y += 500.0) {
      const Eigen::Vector2d xy(x, y);
      const Eigen::Vector2d ll = frame.Inverse(xy);
      worst = std::max(worst, (frame.Forward(ll.x(), ll.y()) - xy).norm());
    }
  }
  EXPECT_LT(worst, 1e-3);
  // Geographic -> local -> geographic too (1e-9 deg ≈ 0.1 mm).
  const Eigen::Vector2d xy = frame.Forward(43.76, 7.39);
  const Eigen::Vector2d back = frame.Inverse(xy);
  EXPECT_NEAR(back.x(), 43.76, 1e-9);
  EXPECT_NEAR(back.y(), 7.39, 1e-9);
  EXPECT_GT(xy.norm(), 3000.0);
}

TEST(LocalFrame, Moves) {
  LocalFrame a(10.0, 20.0);
  LocalFrame b(std::move(a));
  EXPECT_NEAR(b.Forward(10.0, 20.0).norm(), 0.0, 1e-9);
  LocalFrame c(0.0, 0.0);
  c = std::move(b);
  EXPECT_DOUBLE_EQ(c.latitude(), 10.0);
}

TEST(LocalFrame, BadOriginThrows) {
  EXPECT_THROW(LocalFrame(91.0, 0.0), std::runtime_error);
  EXPECT_THROW(LocalFrame(0.0, std::nan("")), std::runtime_error);
  try {
    LocalFrame(0.0, 181.0);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("181"), std::string::npos) << e.what();
  }
}

TEST(LocalFrame, UnprojectablePointThrowsWithPROJsMessage) {
  const LocalFrame frame(43.7384, 7.4246);
  try {
    frame.Forward(100.0, 7.0);  // not a latitude
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("Forward(100, 7)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace navgraph::digital_map
