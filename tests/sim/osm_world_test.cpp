#include "sim/osm/osm_world.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <osmium/handler.hpp>
#include <osmium/handler/node_locations_for_ways.hpp>
#include <osmium/index/map/flex_mem.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/visitor.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace navgraph::sim {
namespace {

const std::string kTiny = NAVGRAPH_SIM_TEST_DATA "/tiny.osm";
const std::string kMonacoPbf = NAVGRAPH_DATA_DIR "/osm/monaco-latest.osm.pbf";
const std::string kMonacoXml = NAVGRAPH_DATA_DIR "/osm/monaco-2019-buildings.osm";

// tiny.osm is laid out in metres around this point (see its header comment).
constexpr double kLat0 = 43.73;
constexpr double kLon0 = 7.42;

double SignedArea(const std::vector<Eigen::Vector2d>& ring) {
  double a = 0.0;
  for (size_t i = 0; i < ring.size(); ++i) {
    const auto& p = ring[i];
    const auto& q = ring[(i + 1) % ring.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

// An independent local projection for points within ~100 m of (kLat0, kLon0): the
// meridian and prime-vertical radii of WGS84 with the first curvature term of the
// transverse Mercator series; error < 1 mm at 100 m.
struct Ellipsoid {
  static constexpr double a = 6378137.0;
  static constexpr double f = 1.0 / 298.257223563;
  static constexpr double e2 = f * (2.0 - f);
  static double N(double phi) { return a / std::sqrt(1.0 - e2 * std::sin(phi) * std::sin(phi)); }
  static double M(double phi) {
    return a * (1.0 - e2) / std::pow(1.0 - e2 * std::sin(phi) * std::sin(phi), 1.5);
  }
};
Eigen::Vector2d NearLocal(double lat, double lon) {
  const double rad = M_PI / 180.0;
  const double phi = lat * rad;
  const double dlam = (lon - kLon0) * rad;
  const double x = Ellipsoid::N(phi) * std::cos(phi) * dlam;
  const double y = Ellipsoid::M((lat + kLat0) / 2 * rad) * (lat - kLat0) * rad +
                   Ellipsoid::N(phi) * std::tan(phi) * std::pow(std::cos(phi) * dlam, 2) / 2;
  return {x, y};
}
// Its inverse to first order, for the fixture's design metres (≈ 1e-9 deg).
LatLon NearGeo(double x, double y) {
  const double rad = M_PI / 180.0;
  LatLon g{kLat0 + y / Ellipsoid::M(kLat0 * rad) / rad, 0.0};
  g.lon = kLon0 + x / (Ellipsoid::N(g.lat * rad) * std::cos(g.lat * rad)) / rad;
  return g;
}

// The node locations of every way of a file, read with a plain osmium pass.
std::map<int64_t, std::vector<osmium::Location>> WayLocations(const std::string& file) {
  struct Handler : osmium::handler::Handler {
    std::map<int64_t, std::vector<osmium::Location>> ways;
    void way(const osmium::Way& w) {
      for (const auto& n : w.nodes()) ways[w.id()].push_back(n.location());
    }
  } handler;
  using Index = osmium::index::map::FlexMem<osmium::unsigned_object_id_type, osmium::Location>;
  Index index;
  osmium::handler::NodeLocationsForWays<Index> locations{index};
  osmium::io::Reader reader(file);
  osmium::apply(reader, locations, handler);
  reader.close();
  return handler.ways;
}

OsmConfig TinyConfig() {
  OsmConfig c;
  c.file = kTiny;
  c.origin = LatLon{kLat0, kLon0};
  return c;
}

const Building* FindBuilding(const WorldDescription& w, int64_t osm_id) {
  for (const auto& b : w.buildings) {
    if (b.source_id == static_cast<uint64_t>(osm_id)) return &b;
  }
  return nullptr;
}

std::vector<const Road*> FindRoads(const WorldDescription& w, int64_t way_id) {
  std::vector<const Road*> out;
  for (const auto& r : w.roads) {
    if (r.source_id == static_cast<uint64_t>(way_id)) out.push_back(&r);
  }
  return out;
}

// ---- Tags ------------------------------------------------------------------------------

TEST(OsmTags, ParseLength) {
  EXPECT_DOUBLE_EQ(*ParseLength("12"), 12.0);
  EXPECT_DOUBLE_EQ(*ParseLength("12 m"), 12.0);
  EXPECT_DOUBLE_EQ(*ParseLength("12.5m"), 12.5);
  EXPECT_DOUBLE_EQ(*ParseLength(" 12,5 "), 12.5);
  EXPECT_DOUBLE_EQ(*ParseLength("40'"), 40 * 0.3048);
  EXPECT_DOUBLE_EQ(*ParseLength("40 ft"), 40 * 0.3048);
  EXPECT_DOUBLE_EQ(*ParseLength("12'6\""), 12 * 0.3048 + 6 * 0.0254);
  for (const char* bad :
       {"", "tall", "12 storeys", "-3", "0", "m", "nan", "inf", "12'x", "1.2.3"}) {
    EXPECT_FALSE(ParseLength(bad).has_value()) << bad;
  }
}

TEST(OsmTags, RoadKinds) {
  EXPECT_EQ(RoadKindOf("motorway"), RoadKind::kPrimary);
  EXPECT_EQ(RoadKindOf("trunk"), RoadKind::kPrimary);
  EXPECT_EQ(RoadKindOf("primary_link"), RoadKind::kPrimary);
  EXPECT_EQ(RoadKindOf("secondary"), RoadKind::kSecondary);
  EXPECT_EQ(RoadKindOf("tertiary"), RoadKind::kTertiary);
  EXPECT_EQ(RoadKindOf("living_street"), RoadKind::kResidential);
  EXPECT_EQ(RoadKindOf("unclassified"), RoadKind::kResidential);
  EXPECT_EQ(RoadKindOf("service"), RoadKind::kService);
  for (const char* p : {"pedestrian", "footway", "path", "steps", "cycleway"}) {
    EXPECT_EQ(RoadKindOf(p), RoadKind::kPedestrian) << p;
  }
  EXPECT_FALSE(RoadKindOf("construction"));
  EXPECT_FALSE(RoadKindOf("bus_stop"));
}

TEST(OsmTags, Sidewalks) {
  auto sides = [](std::string_view v, RoadKind k) {
    const SidewalkSides s = ParseSidewalk(v, k);
    return std::make_pair(s.left, s.right);
  };
  using P = std::pair<bool, bool>;
  EXPECT_EQ(sides("both", RoadKind::kService), P(true, true));
  EXPECT_EQ(sides("left", RoadKind::kPrimary), P(true, false));
  EXPECT_EQ(sides("right", RoadKind::kPrimary), P(false, true));
  EXPECT_EQ(sides("no", RoadKind::kPrimary), P(false, false));
  EXPECT_EQ(sides("none", RoadKind::kResidential), P(false, false));
  EXPECT_EQ(sides("separate", RoadKind::kResidential), P(false, false));
  EXPECT_EQ(sides("", RoadKind::kResidential), P(true, true));
  EXPECT_EQ(sides("", RoadKind::kTertiary), P(true, true));
  EXPECT_EQ(sides("", RoadKind::kService), P(false, false));
  EXPECT_EQ(sides("", RoadKind::kPedestrian), P(false, false));
}

// ---- The hand-written fixture ----------------------------------------------------------

TEST(OsmWorldTiny, BuildingsAndTheirHeights) {
  const OsmConfig config = TinyConfig();
  const WorldDescription w = LoadOsmWorld(config);
  std::multiset<int64_t> sources;
  for (const auto& b : w.buildings) sources.insert(static_cast<int64_t>(b.source_id));
  // Way 17 is building=no; relation 101 has two outers, one Building each.
  EXPECT_EQ(sources, (std::multiset<int64_t>{10, 11, 12, 13, 14, 15, 16, -100, -101, -101}));

  auto height = [&](int64_t id) { return FindBuilding(w, id)->height; };
  EXPECT_DOUBLE_EQ(height(10), 12.0);         // height="12 m"
  EXPECT_DOUBLE_EQ(height(11), 15.0);         // building:levels=4 + roof:levels=1
  EXPECT_DOUBLE_EQ(height(13), 40 * 0.3048);  // height="40'"
  EXPECT_DOUBLE_EQ(height(14), 6.0);          // height="tall": building:levels=2
  EXPECT_DOUBLE_EQ(height(-100), 20.0);       // the relation's tags
  for (const auto& b : w.buildings) {
    if (b.source_id == static_cast<uint64_t>(-101)) {
      EXPECT_DOUBLE_EQ(b.height, 9.0);
    }
  }
  for (int64_t id : {10, 11, 13, 14, 15, 16, -100, -101}) {
    EXPECT_EQ(FindBuilding(w, id)->height_from_tags, id != 15) << id;
  }
  // Way 12 has no height tags: a seeded whole number of storeys.
  const Building& untagged = *FindBuilding(w, 12);
  EXPECT_FALSE(untagged.height_from_tags);
  EXPECT_DOUBLE_EQ(untagged.height, SeededHeight(config, 12));
  EXPECT_GE(untagged.height, 2 * 3.0);
  EXPECT_LE(untagged.height, 8 * 3.0);
  EXPECT_DOUBLE_EQ(std::fmod(untagged.height, 3.0), 0.0);
  // The same seed gives the same height; other seeds do not all agree.
  EXPECT_DOUBLE_EQ(FindBuilding(LoadOsmWorld(config), 12)->height, untagged.height);
  std::set<double> across_seeds;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    OsmConfig c = config;
    c.seed = seed;
    across_seeds.insert(FindBuilding(LoadOsmWorld(c), 12)->height);
  }
  EXPECT_GT(across_seeds.size(), 1u);
  // level_height scales the levels.
  OsmConfig tall = config;
  tall.level_height = 4.0;
  EXPECT_DOUBLE_EQ(FindBuilding(LoadOsmWorld(tall), 11)->height, 20.0);
}

TEST(OsmWorldTiny, FootprintsInMetresAndOriented) {
  const WorldDescription w = LoadOsmWorld(TinyConfig());
  // Every vertex is one of its way's nodes projected independently (to 2 mm).
  const auto ways = WayLocations(kTiny);
  for (int64_t id : {10, 11, 12, 13, 14, 15, 16}) {
    const Building& b = *FindBuilding(w, id);
    const auto& nodes = ways.at(id);
    ASSERT_EQ(b.footprint.outer.size() + 1, nodes.size()) << id;  // the way is closed
    for (const auto& v : b.footprint.outer) {
      double nearest = 1e9;
      for (const auto& n : nodes)
        nearest = std::min(nearest, (NearLocal(n.lat(), n.lon()) - v).norm());
      EXPECT_LT(nearest, 2e-3) << id;
    }
    EXPECT_GT(SignedArea(b.footprint.outer), 0.0) << id;
    EXPECT_TRUE(b.footprint.holes.empty()) << id;
  }
  // Way 10 is the rectangle [10, 30] x [10, 20] m, drawn clockwise in the file; the
  // file's 7-decimal coordinates are within 7 mm of those design metres.
  const Building& a = *FindBuilding(w, 10);
  EXPECT_NEAR(SignedArea(a.footprint.outer), 200.0, 0.3);
  Eigen::Vector2d lo = a.footprint.outer[0], hi = lo;
  for (const auto& v : a.footprint.outer) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  EXPECT_NEAR(lo.x(), 10.0, 7e-3);
  EXPECT_NEAR(lo.y(), 10.0, 7e-3);
  EXPECT_NEAR(hi.x(), 30.0, 7e-3);
  EXPECT_NEAR(hi.y(), 20.0, 7e-3);
  // Relation 100: a 30 x 30 m outer (clockwise in the file) with a 10 x 10 m hole
  // (counter-clockwise in the file).
  const Building& mp = *FindBuilding(w, -100);
  ASSERT_EQ(mp.footprint.outer.size(), 4u);
  ASSERT_EQ(mp.footprint.holes.size(), 1u);
  EXPECT_NEAR(SignedArea(mp.footprint.outer), 900.0, 0.5);
  EXPECT_NEAR(SignedArea(mp.footprint.holes[0]), -100.0, 0.2);
  // Relation 101: two 10 x 10 m outers.
  for (const auto& b : w.buildings) {
    if (b.source_id != static_cast<uint64_t>(-101)) continue;
    EXPECT_NEAR(SignedArea(b.footprint.outer), 100.0, 0.2);
  }
}

TEST(OsmWorldTiny, Roads) {
  const WorldDescription w = LoadOsmWorld(TinyConfig());
  std::set<int64_t> sources;
  for (const auto& r : w.roads) sources.insert(static_cast<int64_t>(r.source_id));
  // 36 is in a tunnel, 37 is highway=construction.
  EXPECT_EQ(sources, (std::set<int64_t>{30, 31, 32, 33, 34, 35}));

  const auto street = FindRoads(w, 30);
  ASSERT_EQ(street.size(), 1u);
  const Road& s = *street[0];
  EXPECT_EQ(s.kind, RoadKind::kSecondary);
  EXPECT_EQ(s.lanes, 3);
  EXPECT_DOUBLE_EQ(s.lane_width, 3.5);  // width=10.5 over 3 lanes
  EXPECT_DOUBLE_EQ(s.carriageway_width(), 10.5);
  EXPECT_DOUBLE_EQ(s.sidewalk_width, 2.0);  // sidewalk=left (one width for both sides)
  EXPECT_DOUBLE_EQ(s.kerb_height, 0.12);
  EXPECT_FALSE(s.oneway);
  ASSERT_EQ(s.centerline.size(), 4u);
  EXPECT_NEAR((s.centerline.front() - Eigen::Vector2d(-80, -10)).norm(), 0.0, 7e-3);
  EXPECT_NEAR((s.centerline.back() - Eigen::Vector2d(80, -10)).norm(), 0.0, 7e-3);

  const Road& oneway = *FindRoads(w, 33)[0];  // residential, oneway=yes, no other tags
  EXPECT_EQ(oneway.kind, RoadKind::kResidential);
  EXPECT_TRUE(oneway.oneway);
  EXPECT_EQ(oneway.lanes, 1);
  EXPECT_DOUBLE_EQ(oneway.lane_width, 3.0);
  EXPECT_DOUBLE_EQ(oneway.sidewalk_width, 2.0);

  const Road& service = *FindRoads(w, 34)[0];
  EXPECT_EQ(service.kind, RoadKind::kService);
  EXPECT_DOUBLE_EQ(service.sidewalk_width, 0.0);
  EXPECT_DOUBLE_EQ(FindRoads(w, 35)[0]->sidewalk_width, 2.0);  // sidewalk=both

  for (int64_t id : {31, 32}) {
    const Road& footway = *FindRoads(w, id)[0];
    EXPECT_EQ(footway.kind, RoadKind::kPedestrian);
    EXPECT_DOUBLE_EQ(footway.sidewalk_width, 0.0);
  }
}

TEST(OsmWorldTiny, CrossingsLieAcrossTheRoad) {
  const WorldDescription w = LoadOsmWorld(TinyConfig());
  // Node 300 (highway=crossing) and node 301 (on footway=crossing 32) lie on road 30;
  // node 304 is a highway=crossing on a footway only: no carriageway to cross.
  ASSERT_EQ(w.crossings.size(), 2u);
  const Eigen::Vector2d centres[] = {{0.0, -10.0}, {20.0, -10.0}};
  for (size_t i = 0; i < 2; ++i) {
    const Crossing& c = w.crossings[i];
    EXPECT_NEAR((c.center - centres[i]).norm(), 0.0, 7e-3) << i;
    EXPECT_NEAR(c.along.norm(), 1.0, 1e-12);
    EXPECT_NEAR(std::abs(c.along.y()), 1.0, 1e-3) << "road 30 runs east-west";
    EXPECT_DOUBLE_EQ(c.length, 10.5);
  }
}

TEST(OsmWorldTiny, AreasAndProps) {
  const WorldDescription w = LoadOsmWorld(TinyConfig());
  ASSERT_EQ(w.areas.size(), 4u);                     // ways 40..43 in id order
  EXPECT_EQ(w.areas[0].surface, Surface::kGrass);    // leisure=park
  EXPECT_EQ(w.areas[1].surface, Surface::kGravel);   // amenity=parking + surface=gravel
  EXPECT_EQ(w.areas[2].surface, Surface::kPaving);   // place=square
  EXPECT_EQ(w.areas[3].surface, Surface::kAsphalt);  // amenity=parking
  for (const auto& a : w.areas) EXPECT_GT(SignedArea(a.polygon.outer), 0.0);
  EXPECT_NEAR(SignedArea(w.areas[0].polygon.outer), 600.0, 0.5);

  ASSERT_EQ(w.props.size(), 5u);  // nodes 500..504 in id order
  EXPECT_EQ(w.props[0].kind, PropKind::kTree);
  EXPECT_DOUBLE_EQ(w.props[0].size[0], 10.0);  // height=10
  EXPECT_NEAR((w.props[0].position - Eigen::Vector2d(5, 30)).norm(), 0.0, 7e-3);
  EXPECT_EQ(w.props[1].kind, PropKind::kPole);
  EXPECT_NEAR((w.props[1].position - Eigen::Vector2d(0, -3)).norm(), 0.0, 7e-3);
  EXPECT_EQ(w.props[2].kind, PropKind::kBollard);
  EXPECT_EQ(w.props[3].kind, PropKind::kBench);
  EXPECT_NEAR(w.props[3].heading, 0.0, 1e-12);  // direction=90: facing east
  EXPECT_EQ(w.props[4].kind, PropKind::kTree);
  EXPECT_DOUBLE_EQ(w.props[4].size[0], 8.0);  // untagged: the default
  for (const auto& p : w.props) {
    for (double s : p.size) EXPECT_GE(s, 0.0);
    EXPECT_GT(p.size[0], 0.0);
  }
}

TEST(OsmWorldTiny, IdsGeoreferenceAndDeterminism) {
  const WorldDescription w = LoadOsmWorld(TinyConfig());
  std::vector<uint32_t> ids;
  for (const auto& b : w.buildings) ids.push_back(b.id);
  for (const auto& r : w.roads) ids.push_back(r.id);
  for (const auto& a : w.areas) ids.push_back(a.id);
  for (const auto& c : w.crossings) ids.push_back(c.id);
  for (const auto& p : w.props) ids.push_back(p.id);
  // 1.. in this order, without gaps: unique and below the dynamic range.
  for (size_t i = 0; i < ids.size(); ++i) ASSERT_EQ(ids[i], i + 1);
  EXPECT_LT(ids.back(), kDynamicInstanceBase);
  EXPECT_EQ(w.buildings.front().source_id, 10u);  // ways in id order, then relations

  EXPECT_EQ(w.name, "tiny.osm");
  EXPECT_DOUBLE_EQ(w.georeference.latitude, kLat0);
  EXPECT_DOUBLE_EQ(w.georeference.longitude, kLon0);
  EXPECT_EQ(w.georeference.projection,
            "+proj=tmerc +lat_0=43.73 +lon_0=7.42 +k=1 +x_0=0 +y_0=0 +ellps=WGS84");
  EXPECT_EQ(w.georeference.attribution, "© OpenStreetMap contributors");
  // No box: the bounds are those of the data (the tree at x = 100 m, road 30 at -80 m,
  // road 33 at y = -60 m, relation 101 up to y = 55 m).
  EXPECT_NEAR(w.min.x(), -80.0, 7e-3);
  EXPECT_NEAR(w.max.x(), 100.0, 7e-3);
  EXPECT_NEAR(w.min.y(), -60.0, 7e-3);
  EXPECT_NEAR(w.max.y(), 55.0, 7e-3);

  const WorldDescription again = LoadOsmWorld(TinyConfig());
  ASSERT_EQ(again.buildings.size(), w.buildings.size());
  for (size_t i = 0; i < w.buildings.size(); ++i) {
    EXPECT_EQ(again.buildings[i].footprint.outer, w.buildings[i].footprint.outer);
    EXPECT_EQ(again.buildings[i].height, w.buildings[i].height);
  }
  // Without an origin: the centre of the data.
  OsmConfig centred = TinyConfig();
  centred.origin.reset();
  const WorldDescription c = LoadOsmWorld(centred);
  EXPECT_NEAR((c.min + c.max).x(), 0.0, 0.05);
  EXPECT_NEAR((c.min + c.max).y(), 0.0, 0.05);
}

TEST(OsmWorldTiny, BboxClipping) {
  OsmConfig config = TinyConfig();
  config.origin.reset();  // the box centre, which is (kLat0, kLon0)
  const LatLon lo = NearGeo(-70.0, -52.0);
  const LatLon hi = NearGeo(70.0, 52.0);
  config.bbox = LatLonBox{lo.lat, lo.lon, hi.lat, hi.lon};
  const WorldDescription w = LoadOsmWorld(config);
  EXPECT_NEAR(w.georeference.latitude, kLat0, 1e-6);
  EXPECT_NEAR(w.georeference.longitude, kLon0, 1e-6);
  // The world's bounds are the box in metres.
  EXPECT_NEAR(w.min.x(), -70.0, 0.01);
  EXPECT_NEAR(w.max.x(), 70.0, 0.01);
  EXPECT_NEAR(w.min.y(), -52.0, 0.01);
  EXPECT_NEAR(w.max.y(), 52.0, 0.01);

  // Building 15 (centroid x = 87.5 m) is out; 16 (x in [60, 76], centroid 68 m) is in,
  // whole; relation 101 (y up to 55 m, centroids at 50 m) is in, whole.
  EXPECT_EQ(FindBuilding(w, 15), nullptr);
  ASSERT_NE(FindBuilding(w, 16), nullptr);
  EXPECT_NEAR(SignedArea(FindBuilding(w, 16)->footprint.outer), 160.0, 0.3);

  // Road 30 (x from -80 to 80 m) is cut at the box.
  const auto street = FindRoads(w, 30);
  ASSERT_EQ(street.size(), 1u);
  EXPECT_NEAR(street[0]->centerline.front().x(), w.min.x(), 1e-9);
  EXPECT_NEAR(street[0]->centerline.back().x(), w.max.x(), 1e-9);
  EXPECT_NEAR(street[0]->centerline.front().y(), -10.0, 7e-3);
  ASSERT_EQ(street[0]->centerline.size(), 4u);
  // Road 35 leaves the box at x = 70 m and comes back: two pieces, same source.
  const auto loop = FindRoads(w, 35);
  ASSERT_EQ(loop.size(), 2u);
  EXPECT_NEAR(loop[0]->centerline.front().x(), 60.0, 7e-3);
  EXPECT_NEAR(loop[0]->centerline.back().x(), w.max.x(), 1e-9);
  EXPECT_NEAR(loop[0]->centerline.back().y(), -45.0, 7e-3);
  EXPECT_NEAR(loop[1]->centerline.front().x(), w.max.x(), 1e-9);
  EXPECT_NEAR(loop[1]->centerline.front().y(), -35.0, 7e-3);
  EXPECT_NEAR(loop[1]->centerline.back().x(), 60.0, 7e-3);
  // Road 33 (y from -60 to -30 m) keeps its part from y = -52 m.
  const auto cut = FindRoads(w, 33);
  ASSERT_EQ(cut.size(), 1u);
  EXPECT_NEAR(cut[0]->centerline.front().y(), w.min.y(), 1e-9);

  // The tree at x = 100 m is out; everything kept lies in the box.
  EXPECT_EQ(w.props.size(), 4u);
  auto inside = [&](const Eigen::Vector2d& p) {
    return p.x() >= w.min.x() - 1e-9 && p.x() <= w.max.x() + 1e-9 && p.y() >= w.min.y() - 1e-9 &&
           p.y() <= w.max.y() + 1e-9;
  };
  for (const auto& p : w.props) EXPECT_TRUE(inside(p.position));
  for (const auto& c : w.crossings) EXPECT_TRUE(inside(c.center));
  for (const auto& r : w.roads)
    for (const auto& p : r.centerline) EXPECT_TRUE(inside(p));
  EXPECT_EQ(w.crossings.size(), 2u);
  EXPECT_EQ(w.areas.size(), 4u);
}

// ---- Errors ----------------------------------------------------------------------------

std::string LoadError(const OsmConfig& config) {
  try {
    LoadOsmWorld(config);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(OsmWorldErrors, FilesThatAreNotThere) {
  using testing::HasSubstr;
  OsmConfig config;
  config.file = "/no/such/dir/city.osm.pbf";
  EXPECT_THROW(LoadOsmWorld(config), std::runtime_error);
  EXPECT_THAT(LoadError(config), HasSubstr("'/no/such/dir/city.osm.pbf' does not exist"));
  config.file = testing::TempDir();
  EXPECT_THAT(LoadError(config), HasSubstr("is a directory"));
}

TEST(OsmWorldErrors, FilesThatAreNotOsm) {
  using testing::HasSubstr;
  OsmConfig config;
  config.file = WriteTemp("osm_world_test_text.osm", "this is not XML\n");
  EXPECT_THAT(LoadError(config), HasSubstr("OSM file '" + config.file + "': XML parsing error"));
  config.file = WriteTemp("osm_world_test_other.osm", "<gpx version=\"1.1\"></gpx>\n");
  EXPECT_THAT(LoadError(config), HasSubstr("Unknown top-level element: gpx"));
  config.file = WriteTemp("osm_world_test_fake.osm.pbf", "this is not a PBF file at all\n");
  EXPECT_THAT(LoadError(config), HasSubstr("OSM file '" + config.file + "': PBF error"));
  config.file = WriteTemp("osm_world_test_empty.osm", "<osm version=\"0.6\"></osm>\n");
  EXPECT_THAT(LoadError(config), HasSubstr("holds no OSM nodes, ways or relations"));
  config.file = NAVGRAPH_SIM_TEST_DATA "/../osm.cmake";
  EXPECT_THAT(LoadError(config), HasSubstr("Could not detect file format"));
  for (const char* name : {"osm_world_test_text.osm", "osm_world_test_other.osm",
                           "osm_world_test_fake.osm.pbf", "osm_world_test_empty.osm"}) {
    std::remove((testing::TempDir() + name).c_str());
  }
}

TEST(OsmWorldErrors, ConfigValidation) {
  using testing::HasSubstr;
  OsmConfig config;
  config.file = kTiny;
  EXPECT_EQ(Validate(config), "");
  EXPECT_THAT(Validate(OsmConfig{}), HasSubstr("file is empty"));

  config.bbox = LatLonBox{43.74, 7.41, 43.73, 7.43};
  EXPECT_THAT(Validate(config),
              HasSubstr("bbox.min_lat = 43.74. Violated constraint: bbox.min_lat < bbox.max_lat"));
  EXPECT_THROW(LoadOsmWorld(config), std::invalid_argument);
  EXPECT_THAT(LoadError(config), HasSubstr("bbox.min_lat"));
  config.bbox = LatLonBox{43.73, 7.43, 43.74, 7.43};
  EXPECT_THAT(Validate(config), HasSubstr("bbox.min_lon = 7.43. Violated constraint"));
  config.bbox = LatLonBox{-95.0, 7.41, 43.74, 7.43};
  EXPECT_THAT(Validate(config),
              HasSubstr("bbox.min_lat = -95. Violated constraint: -90 <= bbox.min_lat <= 90"));
  config.bbox = LatLonBox{43.73, 7.41, 43.74, 190.0};
  EXPECT_THAT(Validate(config), HasSubstr("-180 <= bbox.max_lon <= 180"));
  config.bbox.reset();
  config.origin = LatLon{0.0, -200.0};
  EXPECT_THAT(Validate(config), HasSubstr("origin.lon = -200"));
  config.origin.reset();
  config.level_height = 0.0;
  EXPECT_THAT(Validate(config),
              HasSubstr("level_height = 0. Violated constraint: level_height > 0"));
  config.level_height = 3.0;
  config.kerb_height = 0.3;
  EXPECT_THAT(Validate(config), HasSubstr("kerb_height = 0.3"));
  config.kerb_height = 0.12;
  config.max_seeded_levels = 1;
  EXPECT_THAT(Validate(config), HasSubstr("max_seeded_levels = 1"));
}

// ---- Monaco ----------------------------------------------------------------------------

// The buildings of a file counted by a plain osmium handler over the tags.
struct BuildingCount : osmium::handler::Handler {
  std::set<int64_t> buildings;  // ways positive, relations negative
  int ways = 0, relations = 0, building_relations = 0;
  void way(const osmium::Way& w) {
    ++ways;
    const char* b = w.tags()["building"];
    if (b != nullptr && std::string(b) != "no") buildings.insert(w.id());
  }
  void relation(const osmium::Relation& r) {
    ++relations;
    const char* b = r.tags()["building"];
    if (b != nullptr && std::string(b) != "no") {
      buildings.insert(-r.id());
      ++building_relations;
    }
  }
};

BuildingCount CountBuildings(const std::string& file) {
  BuildingCount count;
  osmium::io::Reader reader(file);
  osmium::apply(reader, count);
  reader.close();
  return count;
}

void ExpectValidFootprints(const WorldDescription& w) {
  for (const auto& b : w.buildings) {
    ASSERT_GE(b.footprint.outer.size(), 3u) << b.source_id;
    EXPECT_GT(SignedArea(b.footprint.outer), 0.0) << b.source_id;
    for (const auto& hole : b.footprint.holes) {
      ASSERT_GE(hole.size(), 3u) << b.source_id;
      EXPECT_LT(SignedArea(hole), 0.0) << b.source_id;
    }
    EXPECT_GT(b.height, 0.0);
  }
}

TEST(OsmWorldMonaco, EveryBuildingOfThePbf) {
  OsmConfig config;
  config.file = kMonacoPbf;
  const WorldDescription w = LoadOsmWorld(config);
  std::set<int64_t> sources;
  for (const auto& b : w.buildings) sources.insert(static_cast<int64_t>(b.source_id));

  const BuildingCount count = CountBuildings(kMonacoPbf);
  EXPECT_EQ(sources, count.buildings);
  // data/README.md: 16 building relations; its 1,181 "building ways" are all the ways
  // of the buildings-only extract, 38 of them untagged members of those relations and
  // one building=no: 1,142 buildings are ways.
  EXPECT_EQ(count.building_relations, 16);
  EXPECT_EQ(sources.size(), 1142u + 16u);
  EXPECT_EQ(CountBuildings(kMonacoXml).ways, 1181);
  ExpectValidFootprints(w);

  // The header box's centre is the origin.
  EXPECT_NEAR(w.georeference.latitude, (43.72335 + 43.75169) / 2, 1e-9);
  EXPECT_NEAR(w.georeference.longitude, (7.409205 + 7.448637) / 2, 1e-9);
  EXPECT_EQ(w.georeference.attribution, "© OpenStreetMap contributors");
  // Monaco is ≈ 3 km across.
  EXPECT_GT((w.max - w.min).norm(), 3000.0);
  EXPECT_LT((w.max - w.min).norm(), 5000.0);
}

TEST(OsmWorldMonaco, TheXmlExtractGivesTheSameBuildings) {
  OsmConfig config;
  config.origin = LatLon{43.7384, 7.4246};
  config.file = kMonacoPbf;
  const WorldDescription pbf = LoadOsmWorld(config);
  config.file = kMonacoXml;
  const WorldDescription xml = LoadOsmWorld(config);
  ASSERT_EQ(xml.buildings.size(), pbf.buildings.size());
  EXPECT_TRUE(xml.roads.empty());
  ExpectValidFootprints(xml);
  double worst = 0.0;
  for (size_t i = 0; i < pbf.buildings.size(); ++i) {
    const Building& a = pbf.buildings[i];
    const Building& b = xml.buildings[i];
    ASSERT_EQ(a.source_id, b.source_id);
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.height_from_tags, b.height_from_tags);
    ASSERT_EQ(a.footprint.outer.size(), b.footprint.outer.size()) << a.source_id;
    ASSERT_EQ(a.footprint.holes.size(), b.footprint.holes.size()) << a.source_id;
    for (size_t k = 0; k < a.footprint.outer.size(); ++k) {
      worst = std::max(worst, (a.footprint.outer[k] - b.footprint.outer[k]).norm());
    }
    for (size_t h = 0; h < a.footprint.holes.size(); ++h) {
      ASSERT_EQ(a.footprint.holes[h].size(), b.footprint.holes[h].size());
      for (size_t k = 0; k < a.footprint.holes[h].size(); ++k) {
        worst = std::max(worst, (a.footprint.holes[h][k] - b.footprint.holes[h][k]).norm());
      }
    }
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(OsmWorldMonaco, SeedsChangeOnlyUntaggedHeights) {
  OsmConfig config;
  config.file = kMonacoXml;
  const WorldDescription one = LoadOsmWorld(config);
  config.seed = 2;
  const WorldDescription two = LoadOsmWorld(config);
  ASSERT_EQ(one.buildings.size(), two.buildings.size());
  int differ = 0;
  for (size_t i = 0; i < one.buildings.size(); ++i) {
    if (one.buildings[i].height_from_tags) {
      EXPECT_EQ(one.buildings[i].height, two.buildings[i].height);
    } else {
      differ += one.buildings[i].height != two.buildings[i].height;
    }
  }
  EXPECT_GT(differ, 500);  // of ≈ 1,085 untagged: 6 in 7 differ
}

TEST(OsmWorldMonaco, TheCondamineDistrict) {
  OsmConfig config;
  config.file = kMonacoPbf;
  config.bbox = kMonacoCondamine;
  const WorldDescription w = LoadOsmWorld(config);
  // ≈ 700 m x 690 m around (43.7345, 7.4185).
  EXPECT_NEAR(w.max.x() - w.min.x(), 700.0, 10.0);
  EXPECT_NEAR(w.max.y() - w.min.y(), 690.0, 10.0);
  EXPECT_NEAR(w.georeference.latitude, 43.7345, 1e-9);
  EXPECT_NEAR(w.georeference.longitude, 7.4185, 1e-9);
  EXPECT_GT(w.buildings.size(), 400u);
  EXPECT_GT(w.roads.size(), 400u);
  EXPECT_GT(w.crossings.size(), 80u);
  ExpectValidFootprints(w);
  double length = 0.0;
  for (const auto& r : w.roads) {
    for (size_t i = 0; i + 1 < r.centerline.size(); ++i) {
      length += (r.centerline[i + 1] - r.centerline[i]).norm();
    }
  }
  std::printf("Condamine: %zu buildings, %zu roads (%.0f m), %zu crossings, %zu areas, %zu props\n",
              w.buildings.size(), w.roads.size(), length, w.crossings.size(), w.areas.size(),
              w.props.size());
}

}  // namespace
}  // namespace navgraph::sim
