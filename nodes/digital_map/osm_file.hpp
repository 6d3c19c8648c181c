#pragma once

// OpenStreetMap files as they are: the tagged nodes, the tagged ways and the areas (closed
// ways and multipolygon relations, assembled) of an .osm (XML), .osm.pbf, .osm.bz2,
// .osm.gz or .opl file, read with libosmium, in WGS84. The one reader of OSM files: the
// digital map (digital_map.hpp) takes its buildings and streets from it, the simulator
// its whole world (sim/osm/osm_world.hpp). What the tags mean is left to them.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "digital_map/local_frame.hpp"

namespace navgraph::digital_map {

// The tags of one object, in file order.
struct OsmTags {
  std::vector<std::pair<std::string, std::string>> items;

  // The value of `key`, "" when the object has no such tag.
  std::string_view operator[](std::string_view key) const {
    for (const auto& [k, v] : items)
      if (k == key) return v;
    return {};
  }
  bool empty() const { return items.empty(); }
};

// A ring of a polygon, not closed (its last vertex is not the first again), without
// repeated consecutive vertices.
using GeoRing = std::vector<LatLon>;

struct GeoPolygon {
  GeoRing outer;
  std::vector<GeoRing> holes;
};

struct OsmNode {
  int64_t id = 0;
  LatLon location;
  OsmTags tags;
};

struct OsmWay {
  int64_t id = 0;
  // The located nodes in way order, repeated consecutive locations dropped; node_ids
  // beside them. A node the extract lacks is skipped (extracts cut ways at their border).
  std::vector<LatLon> points;
  std::vector<int64_t> node_ids;
  OsmTags tags;
};

struct OsmArea {
  int64_t id = 0;                 // the way's id (positive) or the relation's (negative)
  std::vector<GeoPolygon> parts;  // one per outer ring, with its holes
  OsmTags tags;
};

struct OsmData {
  std::vector<OsmNode> nodes;           // tagged nodes with a location, in file order
  std::vector<OsmWay> ways;             // tagged ways with two or more points, in file order
  std::vector<OsmArea> areas;           // as libosmium assembles them
  uint64_t objects = 0;                 // every node, way and relation of the file
  std::optional<LatLonBox> header_box;  // the file header's bounds, when it has them
};

struct OsmReadOptions {
  // An area is assembled from a closed way or a multipolygon relation with a tag of one
  // of these keys.
  std::vector<std::string> area_keys = {"building", "landuse", "leisure",      "place",
                                        "amenity",  "highway", "area:highway", "surface"};
};

// Reads `file`. Throws std::runtime_error naming the file when it does not exist, is a
// directory, cannot be read, is not OSM (libosmium's message) or holds no OSM object.
OsmData ReadOsmFile(const std::string& file, const OsmReadOptions& options = {});

// A WGS84 box that grows to hold the locations added; none before the first.
struct LatLonBounds {
  std::optional<LatLonBox> box;
  void Add(const LatLon& l);
};

// The box of every location of `data` (nodes, ways, areas' outer rings); none when empty.
std::optional<LatLonBox> DataBox(const OsmData& data);

// OSM's yes of a boolean tag (Key:oneway, Key:area, ...): "yes", "true" or "1".
inline bool IsYes(std::string_view v) { return v == "yes" || v == "true" || v == "1"; }

// The order of OSM ids as both readers keep their objects: ways (positive ids) before
// relations (negative), each by id.
inline bool OsmIdOrder(int64_t a, int64_t b) {
  return std::make_pair(a < 0, a < 0 ? -a : a) < std::make_pair(b < 0, b < 0 ? -b : b);
}

}  // namespace navgraph::digital_map
