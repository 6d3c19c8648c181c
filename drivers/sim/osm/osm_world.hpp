#pragma once

// A WorldDescription (sim/world/world.hpp) from OpenStreetMap: buildings with heights,
// roads with lanes and sidewalks, crossings, ground areas and props, read from an .osm
// (XML) or .osm.pbf file by the digital map's OSM reader (digital_map/osm_file.hpp) and
// projected into its local transverse Mercator frame (digital_map/local_frame.hpp). What
// the tags mean follows the OSM wiki (Key:building, Key:height, Key:building:levels,
// Key:highway, Key:lanes, Key:sidewalk, Tag:highway=crossing).
//
// Not read: min_height / building:min_level and building:part (a building is one prism
// from the ground), roof shapes, layers and bridges (everything lies on z = 0). Roads in
// tunnels (tunnel=yes, building_passage) and indoor highways are left out; they are not
// visible from the street. world.hpp's Road has one sidewalk width for both sides, so a
// road with a sidewalk on one side only (sidewalk=left/right) gets it on both; props
// stand at base_z = 0.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "digital_map/local_frame.hpp"
#include "sim/world/world.hpp"

namespace navgraph::sim {

// The digital map's geodesy (nodes/digital_map/local_frame.hpp).
using digital_map::LatLon;
using digital_map::LatLonBox;
using digital_map::LocalFrame;

struct OsmConfig {
  // The OSM file: .osm (XML), .osm.pbf, also .osm.bz2 / .osm.gz / .opl.
  std::string file;
  // The part of the file to load; none = the whole file. Buildings and areas are kept
  // when their centroid lies inside, props and crossings when they do, roads are clipped
  // to it. The box is taken as its enclosing rectangle in the local frame (it differs
  // from the lat/lon box by the meridian convergence: ≈ 2 cm over 800 m at 44°N).
  std::optional<LatLonBox> bbox;
  // The origin of the local frame; none = the centre of the box, else the centre of the
  // file's header box, else the centre of the data read.
  std::optional<LatLon> origin;
  // Seeds the heights of buildings without height / building:levels tags.
  uint64_t seed = 1;
  // Storey height [m] for building:levels (+ roof:levels) and the seeded heights.
  double level_height = 3.0;
  // Seeded heights are a whole number of storeys drawn uniformly in [min, max].
  int min_seeded_levels = 2;
  int max_seeded_levels = 8;
  // Sidewalk width [m] where the road has one and sidewalk:width is not given.
  double sidewalk_width = 2.0;
  // Sidewalk top above the carriageway [m] (0.10–0.15 in practice).
  double kerb_height = 0.12;
  // The world's name; empty = the file's name without its directory.
  std::string name;
};

// The simulator's real-city district: La Condamine, Monaco, between the port (Port
// Hercule) and the Rock, ≈ 700 m x 690 m around (43.7345, 7.4185). From the 2019 Monaco
// extract (data/osm/monaco-latest.osm.pbf) it holds 446 buildings, 457 road pieces
// (22.6 km of centreline), 103 crossings, 14 areas and 167 props.
inline constexpr LatLonBox kMonacoCondamine{43.7314, 7.41415, 43.7376, 7.42285};

// "" or one message per violated constraint, naming the field and its value.
std::string Validate(const OsmConfig& config);

// Reads config.file. Instance ids are assigned by kind, each kind in order of OSM id
// (buildings 1.., then roads, areas, crossings and props), so the same file and config
// give the same world. Throws std::invalid_argument for an invalid config and
// std::runtime_error (naming the file) for a missing, unreadable or non-OSM file.
WorldDescription LoadOsmWorld(const OsmConfig& config);

// ---- The tag interpretations, exposed for tests ---------------------------------------

// A length tag (height=*, width=*) in metres: "12", "12 m", "12.5m", "12,5", "40'",
// "40 ft", "12'6\"". Returns none for anything else, and for values <= 0.
std::optional<double> ParseLength(std::string_view value);

// The RoadKind of a highway=* value, none for ways that are not roads here (construction,
// proposed, platform, elevator, corridor, bus_stop, ...).
std::optional<RoadKind> RoadKindOf(std::string_view highway);

// Which sides of a road carry a sidewalk, from sidewalk=* (both/left/right/no/none/
// separate; "yes" = both). An empty or unknown value gives the default of the kind:
// residential and above both, service and pedestrian none. "separate" (mapped as its own
// footway) gives none: that footway is a road of its own.
struct SidewalkSides {
  bool left = false;
  bool right = false;
};
SidewalkSides ParseSidewalk(std::string_view value, RoadKind kind);

// Total lanes of a road without a lanes=* tag.
int DefaultLanes(RoadKind kind, bool oneway);
// Lane width [m] of a road without a width=* tag.
double DefaultLaneWidth(RoadKind kind);

// The seeded height [m] of a building without height tags: a whole number of storeys in
// [config.min_seeded_levels, config.max_seeded_levels], a function of (config.seed,
// source_id) only.
double SeededHeight(const OsmConfig& config, uint64_t source_id);

}  // namespace navgraph::sim
