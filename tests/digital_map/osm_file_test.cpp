// The OSM reader (nodes/digital_map/osm_file.hpp) on hand-written files whose every object
// is known, and on bad input.
#include "digital_map/osm_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "osm_fixtures.hpp"

namespace navgraph::digital_map {
namespace {

namespace fs = std::filesystem;

class OsmFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("navgraph_osm_file_test_" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  fs::path dir_;
};

using testdata::kBlock;

TEST_F(OsmFileTest, ReadsEveryObjectOfAKnownFile) {
  const OsmData data = ReadOsmFile(Write("block.osm", kBlock));
  EXPECT_EQ(data.objects, 16u + 5u + 1u);  // nodes, ways, relations
  ASSERT_TRUE(data.header_box);
  EXPECT_DOUBLE_EQ(data.header_box->min_lat, 43.7290);
  EXPECT_DOUBLE_EQ(data.header_box->max_lon, 7.4210);

  ASSERT_EQ(data.nodes.size(), 1u);  // only the tagged node
  EXPECT_EQ(data.nodes[0].id, 40);
  EXPECT_EQ(data.nodes[0].tags["highway"], "street_lamp");
  EXPECT_EQ(data.nodes[0].tags["name"], "");

  // Tagged ways only: the building outline and the street (the multipolygon's member ways
  // carry no tags).
  ASSERT_EQ(data.ways.size(), 2u);
  EXPECT_EQ(data.ways[0].id, 10);
  const OsmWay& street = data.ways[1];
  EXPECT_EQ(street.id, 30);
  EXPECT_EQ(street.tags["name"], "Rue du Test");
  EXPECT_EQ(street.node_ids, (std::vector<int64_t>{31, 32, 33}));  // 399 missing, 32 once
  ASSERT_EQ(street.points.size(), 3u);
  EXPECT_DOUBLE_EQ(street.points[2].lat, 43.7308);

  ASSERT_EQ(data.areas.size(), 2u);
  const OsmArea* square = nullptr;
  const OsmArea* block = nullptr;
  for (const OsmArea& a : data.areas) (a.id > 0 ? square : block) = &a;
  ASSERT_TRUE(square && block);
  EXPECT_EQ(square->id, 10);
  EXPECT_EQ(square->tags["height"], "12");
  ASSERT_EQ(square->parts.size(), 1u);
  EXPECT_EQ(square->parts[0].outer.size(), 4u);  // not closed, the repeated node once
  EXPECT_TRUE(square->parts[0].holes.empty());
  EXPECT_EQ(block->id, -20);
  EXPECT_EQ(block->tags["building"], "apartments");
  ASSERT_EQ(block->parts.size(), 1u);
  EXPECT_EQ(block->parts[0].outer.size(), 4u);
  ASSERT_EQ(block->parts[0].holes.size(), 1u);
  EXPECT_EQ(block->parts[0].holes[0].size(), 4u);

  const auto box = DataBox(data);
  ASSERT_TRUE(box);
  EXPECT_DOUBLE_EQ(box->min_lat, 43.7298);
  EXPECT_DOUBLE_EQ(box->min_lon, 7.4195);
  EXPECT_DOUBLE_EQ(box->max_lat, 43.7308);
  EXPECT_DOUBLE_EQ(box->max_lon, 7.4205);
}

TEST_F(OsmFileTest, AreaKeysChooseWhatIsAssembled) {
  OsmReadOptions options;
  options.area_keys = {"landuse"};
  const OsmData data = ReadOsmFile(Write("block.osm", kBlock), options);
  EXPECT_TRUE(data.areas.empty());
  EXPECT_EQ(data.ways.size(), 2u);  // ways do not depend on it
}

TEST_F(OsmFileTest, BadFilesAreErrorsNamingTheFile) {
  auto message = [](const std::string& path) {
    try {
      ReadOsmFile(path);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string missing = (dir_ / "missing.osm").string();
  EXPECT_EQ(message(missing), "OSM file '" + missing + "' does not exist");
  EXPECT_EQ(message(dir_.string()), "OSM file '" + dir_.string() + "' is a directory");
  const std::string garbage = Write("garbage.osm", "this is not xml <<<");
  EXPECT_EQ(message(garbage).rfind("OSM file '" + garbage + "': ", 0), 0u) << message(garbage);
  const std::string empty = Write("empty.osm", "<osm version=\"0.6\"></osm>\n");
  EXPECT_EQ(message(empty),
            "OSM file '" + empty + "' holds no OSM nodes, ways or relations (is it an OSM file?)");
  const std::string pbf = Write("not.osm.pbf", "garbage bytes");
  EXPECT_EQ(message(pbf).rfind("OSM file '" + pbf + "': ", 0), 0u) << message(pbf);
}

}  // namespace
}  // namespace navgraph::digital_map
