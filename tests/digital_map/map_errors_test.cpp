// The map-error model and the OSM writer (nodes/digital_map/map_errors.hpp, osm_writer.hpp):
// a map written and read back is the same map; the errors have the sizes they are set to.
#include "digital_map/map_errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <stdexcept>
#include <string>

#include "digital_map/geometry.hpp"
#include "digital_map/osm_writer.hpp"

namespace navgraph::digital_map {
namespace {

namespace fs = std::filesystem;

Ring Rectangle(double x0, double y0, double x1, double y1, bool ccw = true) {
  Ring r = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  if (!ccw) std::reverse(r.begin(), r.end());
  return r;
}

// A grid of 20 x 20 buildings of 20 m, 30 m apart, one with a courtyard, and two streets.
DigitalMap City() {
  DigitalMap map;
  map.source = "city";
  map.origin = {43.73, 7.42};
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      MapBuilding b;
      b.osm_id = 20 * i + j + 1;
      b.outer = Rectangle(30 * i, 30 * j, 30 * i + 20, 30 * j + 20);
      if (i == 0 && j == 0) b.holes.push_back(Rectangle(5, 5, 15, 15, false));
      map.buildings.push_back(b);
    }
  }
  map.streets.push_back({1, "residential", "Rue \"A\" & <B>", false, {{-5, -5}, {600, -5}}});
  map.streets.push_back({2, "footway", "", true, {{25, 0}, {25, 300}, {100, 300}}});
  map.min = {-5, -5};
  map.max = {600, 600};
  return map;
}

TEST(OsmWriter, AMapWrittenAndReadBackIsTheSameMap) {
  const DigitalMap city = City();
  const fs::path path = fs::temp_directory_path() / "navgraph_osm_writer_test.osm";
  WriteOsmFile(city, path.string());
  std::ifstream written(path);
  const std::string bytes((std::istreambuf_iterator<char>(written)),
                          std::istreambuf_iterator<char>());
  DigitalMapConfig config;
  config.file = path.string();
  config.origin = city.origin;
  const DigitalMap back = LoadDigitalMap(config);
  fs::remove(path);
  ASSERT_EQ(back.buildings.size(), city.buildings.size());
  // Ways come before the relation on reading: the courtyard building is last.
  EXPECT_EQ(back.buildings.back().holes.size(), 1u);
  double worst = 0.0;
  for (size_t k = 0; k + 1 < back.buildings.size(); ++k) {
    const Ring& a = back.buildings[k].outer;
    const Ring& b = city.buildings[k + 1].outer;
    ASSERT_EQ(a.size(), b.size());
    for (size_t v = 0; v < a.size(); ++v) worst = std::max(worst, (a[v] - b[v]).norm());
  }
  EXPECT_LT(worst, 0.012);  // 7 decimals of a degree
  ASSERT_EQ(back.streets.size(), 2u);
  EXPECT_EQ(back.streets[0].name, "Rue \"A\" & <B>");
  EXPECT_TRUE(back.streets[1].oneway);
  EXPECT_EQ(back.streets[1].highway, "footway");
  EXPECT_EQ(back.streets[1].centerline.size(), 3u);
  // The file holds the text, and the same map (built again) gives the same bytes.
  EXPECT_EQ(bytes, ToOsmXml(City()));
}

TEST(MapErrors, TheExactMapIsTheWorld) {
  const DigitalMap city = City();
  const MapWithErrors exact = ApplyMapErrors(city, ExactMap());
  EXPECT_TRUE(exact.missing.empty());
  EXPECT_TRUE(exact.gone.empty());
  ASSERT_EQ(exact.map.buildings.size(), city.buildings.size());
  for (size_t k = 0; k < city.buildings.size(); ++k)
    EXPECT_EQ(exact.map.buildings[k].outer, city.buildings[k].outer);
}

TEST(MapErrors, TheRealisticMapIsAsWrongAsItIsSetToBe) {
  const DigitalMap city = City();
  const MapErrorConfig config = RealisticMap();
  const MapWithErrors real = ApplyMapErrors(city, config);
  const double n = static_cast<double>(city.buildings.size());
  // 400 draws: the shares within 3 binomial standard deviations.
  EXPECT_NEAR(real.missing.size() / n, 0.10, 3 * std::sqrt(0.10 * 0.90 / n));
  EXPECT_NEAR(real.gone.size() / n, 0.05, 3 * std::sqrt(0.05 * 0.95 / n));
  EXPECT_EQ(real.map.buildings.size(), city.buildings.size() - real.missing.size());
  for (const size_t g : real.gone)
    EXPECT_FALSE(std::binary_search(real.missing.begin(), real.missing.end(), g));
  // Offsets (of the centroids: the rotation is about it) have σ 0.5 m per axis; the
  // turn shows in the bottom edge's direction, σ 1°.
  double sum_x2 = 0, sum_y2 = 0, sum_a2 = 0;
  size_t k = 0, m = 0;
  for (size_t i = 0; i < city.buildings.size(); ++i) {
    if (std::binary_search(real.missing.begin(), real.missing.end(), i)) continue;
    const MapBuilding& got = real.map.buildings[k++];
    EXPECT_EQ(got.osm_id, city.buildings[i].osm_id);
    const Eigen::Vector2d d = Centroid(got.outer) - Centroid(city.buildings[i].outer);
    sum_x2 += d.x() * d.x();
    sum_y2 += d.y() * d.y();
    const Eigen::Vector2d edge = got.outer[1] - got.outer[0];
    sum_a2 += std::pow(std::atan2(edge.y(), edge.x()) * 180 / std::numbers::pi, 2);
    ++m;
  }
  EXPECT_NEAR(std::sqrt(sum_x2 / m), 0.5, 0.1);
  EXPECT_NEAR(std::sqrt(sum_y2 / m), 0.5, 0.1);
  EXPECT_NEAR(std::sqrt(sum_a2 / m), 1.0, 0.2);
  // Same seed, same map; another seed, another.
  const MapWithErrors again = ApplyMapErrors(city, config);
  EXPECT_EQ(again.missing, real.missing);
  EXPECT_EQ(again.map.buildings[3].outer, real.map.buildings[3].outer);
  MapErrorConfig other = config;
  other.seed = 2;
  EXPECT_NE(ApplyMapErrors(city, other).missing, real.missing);
}

TEST(MapErrors, SimplifyDropsVerticesWithinTheTolerance) {
  // A square with a 0.3 m notch in one side and a vertex in the middle of another.
  const Ring ring = {{0, 0}, {5, 0}, {10, 0}, {10, 10}, {5.3, 10}, {5, 9.7}, {4.7, 10}, {0, 10}};
  const Ring simplified = SimplifyRing(ring, 0.5);
  EXPECT_EQ(simplified.size(), 4u);
  EXPECT_NEAR(std::abs(SignedArea(simplified)), 100.0, 1e-9);
  EXPECT_EQ(SimplifyRing(ring, 0.1).size(), 7u);  // the notch stays, the collinear vertex goes
  EXPECT_EQ(SimplifyRing(ring, 0.0), ring);
  const Ring triangle = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_EQ(SimplifyRing(triangle, 10.0), triangle);
}

TEST(MapErrors, BadConfigsAreRefused) {
  MapErrorConfig c;
  c.missing_share = 0.8;
  c.gone_share = 0.3;
  EXPECT_NE(Validate(c).find("missing_share + gone_share = 1.1"), std::string::npos) << Validate(c);
  c = {};
  c.offset_sigma = -1;
  EXPECT_NE(Validate(c).find("offset_sigma = -1"), std::string::npos);
  EXPECT_THROW(ApplyMapErrors(City(), c), std::invalid_argument);
  EXPECT_EQ(Validate(RealisticMap()), "");
}

}  // namespace
}  // namespace navgraph::digital_map
