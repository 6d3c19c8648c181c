#pragma once

// The digital map of paper Sec. 3: the building footprints and the street network that a
// robot downloads (OpenStreetMap), in a local metric frame. The localizer matches the
// walls it sees against the footprints' edges (model_image.hpp, walls.hpp); the planner
// routes along the streets. Read with the one OSM reader (osm_file.hpp).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "digital_map/geometry.hpp"
#include "digital_map/local_frame.hpp"

namespace navgraph::digital_map {

struct DigitalMapConfig {
  // The OSM file: .osm (XML), .osm.pbf, .osm.bz2, .osm.gz, .opl.
  std::string file;
  // The origin of the local frame; none = the centre of `bbox`, else of the file's header
  // box, else of the data (the simulator's rule, so that a world and its map agree).
  std::optional<LatLon> origin;
  // The part of the file to keep; none = all. A building is kept when the centroid of its
  // outer ring lies inside (in the local frame), a street when one of its points does.
  std::optional<LatLonBox> bbox;
};

// "" or one line per violated constraint, naming the field and its value.
std::string Validate(const DigitalMapConfig& config);

using Ring = std::vector<Eigen::Vector2d>;  // not closed: the last vertex joins the first

struct MapBuilding {
  int64_t osm_id = 0;       // the way's id, or minus the multipolygon relation's
  Ring outer;               // counter-clockwise
  std::vector<Ring> holes;  // clockwise (courtyards)
};

struct MapStreet {
  int64_t osm_id = 0;
  std::string highway;  // the highway=* value: residential, footway, ...
  std::string name;     // name=*, may be empty
  bool oneway = false;
  std::vector<Eigen::Vector2d> centerline;  // in way order (against it for oneway=-1)
};

struct DigitalMap {
  std::string source;  // the file read
  LatLon origin;       // of the local frame (x east, y north)
  std::string projection;
  // Each outer ring of a building is one MapBuilding; in OSM order (ways, then relations,
  // each by id).
  std::vector<MapBuilding> buildings;
  std::vector<MapStreet> streets;  // by way id
  // The bounds of what is kept (the box itself when one is given).
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
};

// Reads config.file. Throws std::invalid_argument for an invalid config and
// std::runtime_error naming the file for one that is missing, unreadable, not OSM, or
// holds no building (a map without walls cannot localize anything).
DigitalMap LoadDigitalMap(const DigitalMapConfig& config);

// The origin of a map's local frame, by the rule the digital map and the simulator's OSM
// worlds share: the one given, else the centre of the box, else the centre of the file's
// header box; none when only the data can tell (then the centre of the data).
std::optional<LatLon> FrameOrigin(const std::optional<LatLon>& origin,
                                  const std::optional<LatLonBox>& bbox,
                                  const std::optional<LatLonBox>& header_box);
LatLon Centre(const LatLonBox& box);

// A box in the local frame: the bounds of its four corners (the frame is not aligned with
// the degrees: the meridians converge); every point of the plane without a box.
Bounds LocalBox(const LocalFrame& frame, const std::optional<LatLonBox>& box);

// A ring in metres, counter-clockwise (ccw) or clockwise; empty when it has fewer than
// three vertices or no area.
Ring ProjectRing(const LocalFrame& frame, const std::vector<LatLon>& ring, bool ccw);

// Whether a highway=* value is a street the robot could drive or walk along (no
// platforms, stops, proposed or razed ways, elevators).
bool IsStreet(std::string_view highway);

}  // namespace navgraph::digital_map
