// The digital map (nodes/digital_map/digital_map.hpp): buildings and streets of known
// files in the local frame, the real Monaco district, and bad input.
#include "digital_map/digital_map.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "digital_map/geometry.hpp"
#include "osm_fixtures.hpp"

namespace navgraph::digital_map {
namespace {

namespace fs = std::filesystem;

// Metres per 0.0001° at 43.73°N: of latitude, of longitude.
constexpr double kLatM = 11.1107;
constexpr double kLonM = 8.0445;

DigitalMapConfig Config(std::string file, std::optional<LatLon> origin = std::nullopt,
                        std::optional<LatLonBox> bbox = std::nullopt) {
  DigitalMapConfig c;
  c.file = std::move(file);
  c.origin = origin;
  c.bbox = bbox;
  return c;
}

class DigitalMapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("navgraph_digital_map_test_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    block_ = (dir_ / "block.osm").string();
    std::ofstream(block_) << testdata::kBlock;
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  std::string block_;
};

TEST_F(DigitalMapTest, BuildingsAndStreetsInTheLocalFrame) {
  const DigitalMap map = LoadDigitalMap(Config(block_));
  // No origin and no box: the centre of the file's <bounds>.
  EXPECT_NEAR(map.origin.lat, 43.73, 1e-12);
  EXPECT_NEAR(map.origin.lon, 7.42, 1e-12);
  EXPECT_EQ(map.projection.rfind("+proj=tmerc +lat_0=43.73", 0), 0u) << map.projection;

  ASSERT_EQ(map.buildings.size(), 2u);  // ways first, then relations
  const MapBuilding& square = map.buildings[0];
  EXPECT_EQ(square.osm_id, 10);
  ASSERT_EQ(square.outer.size(), 4u);
  EXPECT_GT(SignedArea(square.outer), 0.0);  // counter-clockwise
  EXPECT_NEAR(SignedArea(square.outer), kLatM * kLonM, 1.0);
  const Eigen::Vector2d c = Centroid(square.outer);
  EXPECT_NEAR(c.x(), 0.5 * kLonM, 0.05);
  EXPECT_NEAR(c.y(), 0.5 * kLatM, 0.05);
  EXPECT_TRUE(square.holes.empty());

  const MapBuilding& block = map.buildings[1];
  EXPECT_EQ(block.osm_id, -20);
  ASSERT_EQ(block.holes.size(), 1u);
  EXPECT_LT(SignedArea(block.holes[0]), 0.0);  // clockwise
  EXPECT_NEAR(SignedArea(block.outer), 4 * kLatM * 4 * kLonM, 10.0);
  EXPECT_NEAR(-SignedArea(block.holes[0]), 2 * kLatM * 2 * kLonM, 5.0);

  ASSERT_EQ(map.streets.size(), 1u);
  const MapStreet& street = map.streets[0];
  EXPECT_EQ(street.osm_id, 30);
  EXPECT_EQ(street.highway, "residential");
  EXPECT_EQ(street.name, "Rue du Test");
  EXPECT_FALSE(street.oneway);
  ASSERT_EQ(street.centerline.size(), 3u);  // L-shaped: east, then north
  EXPECT_NEAR(street.centerline[1].y() - street.centerline[0].y(), 0.0, 1e-6);
  EXPECT_NEAR(street.centerline[2].x() - street.centerline[1].x(), 0.0, 0.01);

  EXPECT_NEAR(map.min.y(), -2 * kLatM, 0.05);  // the street's first point
  EXPECT_NEAR(map.max.y(), 8 * kLatM, 0.05);   // its last
}

TEST_F(DigitalMapTest, AnOriginShiftsTheFrameAndABoxSelects) {
  const DigitalMap centred = LoadDigitalMap(Config(block_));
  const DigitalMap moved = LoadDigitalMap(Config(block_, LatLon{43.7300, 7.4200}));
  EXPECT_NEAR((moved.buildings[0].outer[0] - centred.buildings[0].outer[0]).norm(), 0.0, 1e-6);
  const DigitalMap north = LoadDigitalMap(Config(block_, LatLon{43.7301, 7.4200}));
  EXPECT_NEAR(north.buildings[0].outer[0].y() - centred.buildings[0].outer[0].y(), -kLatM, 0.01);

  // A box around the square only: the block's centroid and the street lie outside.
  const DigitalMap boxed =
      LoadDigitalMap(Config(block_, std::nullopt, LatLonBox{43.72995, 7.41995, 43.73015, 7.42015}));
  ASSERT_EQ(boxed.buildings.size(), 1u);
  EXPECT_EQ(boxed.buildings[0].osm_id, 10);
  EXPECT_TRUE(boxed.streets.empty());
  EXPECT_NEAR(boxed.max.x() - boxed.min.x(), 2 * kLonM, 0.1);
}

TEST_F(DigitalMapTest, TheMonacoDistrictHoldsTheSimulatorsBuildings) {
  // The same district and rule as the simulator's Monaco world (446 buildings,
  // sim/osm/osm_world.hpp): one reader serves both.
  const DigitalMap map =
      LoadDigitalMap(Config(std::string(NAVGRAPH_DATA_DIR) + "/osm/monaco-latest.osm.pbf",
                            std::nullopt, LatLonBox{43.7314, 7.41415, 43.7376, 7.42285}));
  EXPECT_EQ(map.buildings.size(), 446u);
  EXPECT_GT(map.streets.size(), 300u);
  for (const MapBuilding& b : map.buildings) {
    ASSERT_GE(b.outer.size(), 3u);
    EXPECT_GT(SignedArea(b.outer), 0.0);
  }
}

TEST_F(DigitalMapTest, BadInputIsAnErrorNamingIt) {
  EXPECT_THROW(LoadDigitalMap({}), std::invalid_argument);
  try {
    LoadDigitalMap(Config(block_, std::nullopt, LatLonBox{43.74, 7.42, 43.73, 7.43}));
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bbox.min_lat = 43.74"), std::string::npos) << e.what();
  }
  const std::string streets_only = (dir_ / "streets.osm").string();
  std::ofstream(streets_only) << R"(<osm version="0.6">
  <node id="1" version="1" lat="43.73" lon="7.42"/>
  <node id="2" version="1" lat="43.73" lon="7.421"/>
  <way id="5" version="1"><nd ref="1"/><nd ref="2"/><tag k="highway" v="primary"/></way>
</osm>
)";
  try {
    LoadDigitalMap(Config(streets_only));
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "OSM file '" + streets_only +
                                         "' holds no building (a digital map needs building=* "
                                         "footprints)");
  }
  EXPECT_THROW(LoadDigitalMap(Config((dir_ / "none.osm").string())), std::runtime_error);
}

}  // namespace
}  // namespace navgraph::digital_map
