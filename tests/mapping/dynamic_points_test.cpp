// Pedestrian (and moving car) points left in a map, on a synthetic actors.csv.
#include "mapping/eval/dynamic_points.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace navgraph::mapping {
namespace {

using ::testing::HasSubstr;

constexpr char kHeader[] = "stamp_ns,id,kind,activity,group,x,y,z,heading,vx,vy,height,width\n";

// Pedestrian 7 walks along +x from (0, 0) at 1 m/s for 5 s (10 Hz); pedestrian 9 stands
// at (20, 5) on a 0.12 m sidewalk; car 40 drives along +y at x = -10.
std::string Actors() {
  std::string s = kHeader;
  char buf[256];
  for (int k = 0; k <= 50; ++k) {
    const long long t = 1000000000LL + k * 100000000LL;
    std::snprintf(buf, sizeof buf,
                  "%lld,7,pedestrian,walking,-1,%.3f,0.000,0.000,0.0000,1.0,0.0,1.700,0.450\n", t,
                  0.1 * k);
    s += buf;
    std::snprintf(buf, sizeof buf,
                  "%lld,9,pedestrian,standing,-1,20.000,5.000,0.120,1.5708,0.0,0.0,1.600,0.450\n",
                  t);
    s += buf;
    std::snprintf(buf, sizeof buf,
                  "%lld,40,car,driving,-1,-10.000,%.3f,0.000,1.5708,0.0,5.0,1.500,1.800\n", t,
                  0.5 * k);
    s += buf;
  }
  return s;
}

TEST(ActorsCsv, ParsesTheSimulatorsColumns) {
  const auto a = ParseActorsCsv(Actors(), "actors.csv");
  ASSERT_EQ(a.size(), 153u);
  EXPECT_EQ(a[0].id, 7u);
  EXPECT_EQ(a[0].type, ActorType::kPedestrian);
  EXPECT_EQ(a[0].stamp_ns, 1000000000LL);
  EXPECT_DOUBLE_EQ(a[1].position.z(), 0.12);
  EXPECT_EQ(a[2].type, ActorType::kCar);
  EXPECT_DOUBLE_EQ(a[2].width, 1.8);
}

TEST(ActorsCsv, ErrorsNameFileAndLine) {
  const auto error = [](const std::string& text) {
    try {
      ParseActorsCsv(text, "actors.csv");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(error("stamp_ns,id,kind\n"), HasSubstr("actors.csv:1: header has no column 'x'"));
  EXPECT_THAT(error(std::string(kHeader) + "1,2,pedestrian,w,-1,0,0,0,0,0,0,1.7\n"),
              HasSubstr("actors.csv:2: expected 13 fields, found 12"));
  EXPECT_THAT(error(std::string(kHeader) + "1,2,pedestrian,w,-1,zero,0,0,0,0,0,1.7,0.4\n"),
              HasSubstr("actors.csv:2: x 'zero' is not a finite number"));
  EXPECT_THAT(error(std::string(kHeader) + "1,2,bicycle,w,-1,0,0,0,0,0,0,1.7,0.4\n"),
              HasSubstr("actors.csv:2: kind 'bicycle'"));
  EXPECT_THAT(error(""), HasSubstr("actors.csv: no header line"));
}

TEST(DynamicPoints, CountsPointsInsideBoxesAwayFromSurfaces) {
  const auto actors = ParseActorsCsv(Actors(), "actors.csv");
  std::vector<Eigen::Vector3f> pts;
  std::vector<float> dist;
  const auto add = [&](float x, float y, float z, float d) {
    pts.emplace_back(x, y, z);
    dist.push_back(d);
  };
  add(2.5f, 0.0f, 1.0f, 0.5f);       // 0: in walker 7's path at 1 m height: pedestrian
  add(2.5f, 0.3f, 1.0f, 0.5f);       // 1: 0.3 m to its side: within 0.225 + 0.1: pedestrian
  add(2.5f, 0.4f, 1.0f, 0.5f);       // 2: 0.4 m: outside
  add(2.5f, 0.0f, 0.02f, 0.02f);     // 3: its feet on the ground: the world's (d ≤ 0.15)
  add(5.45f, 0.0f, 1.0f, INFINITY);  // 4: 0.45 past its last position (5.0): within 0.4 + 0.1
  add(5.6f, 0.0f, 1.0f, INFINITY);   // 5: beyond
  add(2.5f, 0.0f, 1.85f, 0.5f);      // 6: above its head (1.7 + 0.1): outside
  add(20.0f, 5.3f, 1.0f, 0.5f);      // 7: standing 9, heading +y: 0.3 along: inside (0.5)
  add(20.3f, 5.0f, 1.0f, 0.5f);      // 8: 0.3 across: inside (0.325)
  add(20.0f, 5.0f, 0.0f, 0.5f);      // 9: below its base 0.12 by 0.12: outside (margin 0.1)
  add(-10.0f, 12.0f, 1.0f, 0.8f);    // 10: in the car's path
  add(-10.0f, 12.0f, 1.7f, 0.8f);    // 11: above the car (1.5 + 0.1)
  add(50.0f, 50.0f, 1.0f, 5.0f);     // 12: nowhere near anyone

  const auto r = FindDynamicPoints(pts, dist, actors);
  EXPECT_EQ(r.points, pts.size());
  EXPECT_EQ(r.candidates, pts.size() - 1);
  EXPECT_EQ(r.pedestrian_indices, (std::vector<uint32_t>{0, 1, 4, 7, 8}));
  EXPECT_EQ(r.pedestrian_points, 5u);
  EXPECT_NEAR(r.pedestrian_share, 5.0 / 13, 1e-12);
  EXPECT_EQ(r.pedestrians_hit, 2u);
  EXPECT_EQ(r.pedestrians_in_truth, 2u);
  EXPECT_EQ(r.car_indices, (std::vector<uint32_t>{10}));
  EXPECT_EQ(r.cars_hit, 1u);
  // The standing pedestrian is one box, not 51; the walker moves 0.1 m per sample.
  EXPECT_EQ(r.boxes, 51u + 1u + 51u);

  DynamicPointsConfig no_cars;
  no_cars.include_cars = false;
  const auto p = FindDynamicPoints(pts, dist, actors, no_cars);
  EXPECT_EQ(p.car_points, 0u);
  EXPECT_EQ(p.cars_in_truth, 0u);
  EXPECT_EQ(p.pedestrian_points, 5u);
}

TEST(DynamicPoints, BadArguments) {
  const std::vector<Eigen::Vector3f> pts(3, Eigen::Vector3f::Zero());
  const std::vector<float> d(2, 1.f);
  EXPECT_THROW(FindDynamicPoints(pts, d, {}), std::invalid_argument);
  DynamicPointsConfig c;
  c.cell = 0;
  EXPECT_NE(Validate(c).find("cell = 0. Violated constraint: 0 < cell"), std::string::npos);
  EXPECT_EQ(Validate(DynamicPointsConfig{}), "");
}

}  // namespace
}  // namespace navgraph::mapping
