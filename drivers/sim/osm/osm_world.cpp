#include "sim/osm/osm_world.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

#include "digital_map/digital_map.hpp"
#include "digital_map/geometry.hpp"
#include "digital_map/local_frame.hpp"
#include "digital_map/osm_file.hpp"
#include "navgraph/base/random.hpp"
#include "navgraph/base/violation.hpp"

namespace navgraph::sim {
namespace {

constexpr double kFoot = 0.3048;  // [m]
constexpr double kInch = 0.0254;  // [m]

// ---- Text ------------------------------------------------------------------------------

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// A non-negative decimal number at the start of s; advances s past it.
std::optional<double> TakeNumber(std::string_view& s) {
  std::string text(s.substr(0, s.find_first_not_of("0123456789.,")));
  if (text.empty()) return std::nullopt;
  std::replace(text.begin(), text.end(), ',', '.');  // "12,5": a decimal comma
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc{} || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  s.remove_prefix(text.size());
  return value;
}

std::optional<int> ParsePositiveInt(std::string_view value) {
  value = Trim(value);
  int n = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), n);
  if (ec != std::errc{} || end != value.data() + value.size() || n <= 0) return std::nullopt;
  return n;
}

std::optional<double> ParseNonNegative(std::string_view value) {
  value = Trim(value);
  const std::optional<double> n = TakeNumber(value);
  if (!n || !value.empty()) return std::nullopt;
  return n;
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

// Seeded heights: SplitMix64 (sim/world/random.hpp), portable and stateless.

// ---- What the file holds, in WGS84 -----------------------------------------------------

using digital_map::GeoPolygon;
using digital_map::GeoRing;
using digital_map::OsmTags;

struct RawBuilding {
  int64_t osm_id = 0;  // ways positive, relations negative
  std::vector<GeoPolygon> parts;
  double height = 0.0;
  bool height_from_tags = false;
};

struct RawArea {
  int64_t osm_id = 0;
  Surface surface = Surface::kGrass;
  std::vector<GeoPolygon> parts;
};

struct RawRoad {
  int64_t way_id = 0;
  Road road;  // all but id, source_id, centerline
  std::vector<LatLon> points;
  std::vector<int64_t> node_ids;  // beside points
};

struct RawProp {
  int64_t node_id = 0;
  Prop prop;  // all but id and position
  LatLon location;
};

uint64_t SourceId(int64_t osm_id) { return static_cast<uint64_t>(osm_id); }

// The building's height from its tags (Key:height, Key:building:levels), none if absent
// or unreadable.
std::optional<double> TaggedHeight(const OsmTags& tags, double level_height) {
  if (const auto h = ParseLength(tags["height"])) return h;
  const auto levels = ParseNonNegative(tags["building:levels"]);
  if (!levels || *levels <= 0.0) return std::nullopt;
  const double roof = ParseNonNegative(tags["roof:levels"]).value_or(0.0);
  return (*levels + roof) * level_height;
}

// The surface of an area's tags, none if it is not one of ours.
std::optional<Surface> AreaSurface(const OsmTags& tags) {
  const std::string_view surface = tags["surface"];
  const std::string_view landuse = tags["landuse"];
  const std::string_view leisure = tags["leisure"];
  const std::string_view highway = tags["highway"];
  const std::string_view amenity = tags["amenity"];
  const bool grass = landuse == "grass" || landuse == "meadow" || landuse == "village_green" ||
                     leisure == "park" || leisure == "garden";
  const bool gravel_landuse = landuse == "gravel" || landuse == "quarry";
  const bool square = tags["place"] == "square" ||
                      (highway == "pedestrian" && digital_map::IsYes(tags["area"])) ||
                      tags["area:highway"] == "pedestrian";
  const std::string_view parking = tags["parking"];
  const bool surface_parking = amenity == "parking" && parking != "underground" &&
                               parking != "multi-storey" && parking != "rooftop";
  if (!grass && !gravel_landuse && !square && !surface_parking) return std::nullopt;
  // An explicit surface=* wins over what the use suggests (a gravel park, a grass car park).
  if (surface == "gravel" || surface == "fine_gravel" || surface == "pebblestone" ||
      surface == "compacted") {
    return Surface::kGravel;
  }
  if (surface == "grass") return Surface::kGrass;
  if (gravel_landuse) return Surface::kGravel;
  if (grass) return Surface::kGrass;
  if (square) return Surface::kPaving;
  return Surface::kAsphalt;  // a surface car park
}

std::optional<Prop> PropOf(const OsmTags& tags) {
  Prop p;
  if (tags["natural"] == "tree") {
    p.kind = PropKind::kTree;
    const double height = ParseLength(tags["height"]).value_or(8.0);
    // circumference is of the trunk at 1 m, diameter_crown across the crown (Key:natural).
    const double trunk =
        ParseLength(tags["circumference"]).value_or(1.0) / (2.0 * std::numbers::pi);
    const double crown = ParseLength(tags["diameter_crown"]).value_or(5.0) / 2.0;
    p.size = {height, trunk, crown};
  } else if (tags["highway"] == "street_lamp") {
    p.kind = PropKind::kPole;
    p.size = {ParseLength(tags["height"]).value_or(6.0), 0.08, 0.0};
  } else if (tags["barrier"] == "bollard") {
    p.kind = PropKind::kBollard;
    p.size = {ParseLength(tags["height"]).value_or(0.9), 0.1, 0.0};
  } else if (tags["amenity"] == "bench") {
    p.kind = PropKind::kBench;
    p.size = {ParseLength(tags["length"]).value_or(1.8), 0.6,
              ParseLength(tags["height"]).value_or(0.85)};
    // direction=* is the way the sitter faces, clockwise from north [deg].
    if (const auto d = ParseNonNegative(tags["direction"])) {
      p.heading = std::remainder(std::numbers::pi / 2 - *d * std::numbers::pi / 180.0,
                                 2.0 * std::numbers::pi);
    }
  } else {
    return std::nullopt;
  }
  return p;
}

// A road from a way, none for ways that are not roads here.
std::optional<RawRoad> RoadOf(const digital_map::OsmWay& way, const OsmConfig& config) {
  const OsmTags& tags = way.tags;
  const std::string_view highway = tags["highway"];
  if (highway.empty()) return std::nullopt;
  const std::optional<RoadKind> kind = RoadKindOf(highway);
  if (!kind || digital_map::IsYes(tags["area"]) || tags["area:highway"] != "") return std::nullopt;
  const std::string_view tunnel = tags["tunnel"];
  if ((!tunnel.empty() && tunnel != "no") || digital_map::IsYes(tags["indoor"]))
    return std::nullopt;
  RawRoad raw;
  raw.way_id = way.id;
  raw.points = way.points;
  raw.node_ids = way.node_ids;
  Road& road = raw.road;
  road.source_id = SourceId(way.id);
  road.kind = *kind;
  const std::string_view oneway = tags["oneway"];
  road.oneway = digital_map::IsYes(oneway) || oneway == "-1" || tags["junction"] == "roundabout" ||
                highway == "motorway";
  if (oneway == "-1") {  // drawn against the traffic
    std::reverse(raw.points.begin(), raw.points.end());
    std::reverse(raw.node_ids.begin(), raw.node_ids.end());
  }
  road.lanes = ParsePositiveInt(tags["lanes"]).value_or(DefaultLanes(*kind, road.oneway));
  const std::optional<double> width = ParseLength(tags["width"]);
  road.lane_width = width ? *width / road.lanes : DefaultLaneWidth(*kind);
  SidewalkSides sides = ParseSidewalk(tags["sidewalk"], *kind);
  if (tags["sidewalk"].empty()) {  // the newer per-side scheme
    if (const auto both = tags["sidewalk:both"]; !both.empty()) {
      sides.left = sides.right = both == "yes";
    }
    if (const auto left = tags["sidewalk:left"]; !left.empty()) sides.left = left == "yes";
    if (const auto right = tags["sidewalk:right"]; !right.empty()) sides.right = right == "yes";
  }
  // Road has one sidewalk width for both sides (world.hpp): a road with a sidewalk on
  // one side gets it on both.
  std::optional<double> sidewalk_width = ParseLength(tags["sidewalk:width"]);
  if (!sidewalk_width) sidewalk_width = ParseLength(tags["sidewalk:both:width"]);
  road.sidewalk_width =
      (sides.left || sides.right) ? sidewalk_width.value_or(config.sidewalk_width) : 0.0;
  road.sidewalk_left = sides.left;
  road.sidewalk_right = sides.right;
  road.kerb_height = config.kerb_height;
  return raw;
}

// What LoadOsmWorld keeps of the file, with the tags interpreted.
struct Collected {
  std::vector<RawBuilding> buildings;
  std::vector<RawArea> areas;
  std::vector<RawRoad> roads;
  std::vector<RawProp> props;
  std::map<int64_t, LatLon> crossing_nodes;      // highway=crossing
  std::map<int64_t, LatLon> crossing_way_nodes;  // nodes of footway=crossing
};

Collected Interpret(const digital_map::OsmData& data, const OsmConfig& config) {
  Collected out;
  for (const digital_map::OsmNode& node : data.nodes) {
    if (node.tags["highway"] == "crossing") out.crossing_nodes[node.id] = node.location;
    if (std::optional<Prop> prop = PropOf(node.tags))
      out.props.push_back({node.id, *prop, node.location});
  }
  for (const digital_map::OsmWay& way : data.ways) {
    std::optional<RawRoad> raw = RoadOf(way, config);
    if (!raw) continue;
    if (way.tags["footway"] == "crossing" || way.tags["cycleway"] == "crossing") {
      for (size_t i = 0; i < way.points.size(); ++i)
        out.crossing_way_nodes.emplace(way.node_ids[i], way.points[i]);
    }
    out.roads.push_back(std::move(*raw));
  }
  // Closed ways and multipolygon relations assembled by the reader.
  for (const digital_map::OsmArea& area : data.areas) {
    const std::string_view building = area.tags["building"];
    if (!building.empty() && building != "no") {
      RawBuilding b;
      b.osm_id = area.id;
      b.parts = area.parts;
      if (const auto h = TaggedHeight(area.tags, config.level_height)) {
        b.height = *h;
        b.height_from_tags = true;
      } else {
        b.height = SeededHeight(config, SourceId(area.id));
      }
      out.buildings.push_back(std::move(b));
      continue;
    }
    if (const std::optional<Surface> surface = AreaSurface(area.tags))
      out.areas.push_back({area.id, *surface, area.parts});
  }
  return out;
}

// ---- Geometry in the local frame -------------------------------------------------------

using Ring = std::vector<Eigen::Vector2d>;

using digital_map::Centroid;
using digital_map::SignedArea;

using Rect = digital_map::Bounds;  // the one growing box

// Liang–Barsky: the parameter range [t0, t1] ⊆ [0, 1] of a + t (b - a) inside the rect,
// false if the segment misses it.
bool ClipSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Rect& r, double& t0,
                 double& t1) {
  const Eigen::Vector2d d = b - a;
  t0 = 0.0;
  t1 = 1.0;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a.x() - r.min.x(), r.max.x() - a.x(), a.y() - r.min.y(), r.max.y() - a.y()};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return false;
  }
  return true;
}

// The pieces of a polyline inside the rect.
std::vector<std::vector<Eigen::Vector2d>> ClipPolyline(const std::vector<Eigen::Vector2d>& line,
                                                       const Rect& r) {
  std::vector<std::vector<Eigen::Vector2d>> pieces;
  std::vector<Eigen::Vector2d> current;
  auto close = [&] {
    if (current.size() >= 2) pieces.push_back(std::move(current));
    current.clear();
  };
  auto push = [&](const Eigen::Vector2d& p) {
    if (current.empty() || (current.back() - p).squaredNorm() > 1e-12) current.push_back(p);
  };
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    double t0 = 0.0, t1 = 1.0;
    if (!ClipSegment(line[i], line[i + 1], r, t0, t1)) {
      close();
      continue;
    }
    const Eigen::Vector2d d = line[i + 1] - line[i];
    if (t0 > 0.0) close();  // entered from outside
    push(line[i] + t0 * d);
    push(t1 < 1.0 ? Eigen::Vector2d(line[i] + t1 * d) : line[i + 1]);
    if (t1 < 1.0) close();  // left the box
  }
  close();
  return pieces;
}

double Length(const std::vector<Eigen::Vector2d>& line) {
  double l = 0.0;
  for (size_t i = 0; i + 1 < line.size(); ++i) l += (line[i + 1] - line[i]).norm();
  return l;
}

class Projector {
 public:
  explicit Projector(const LocalFrame& frame) : frame_(frame) {}

  Eigen::Vector2d operator()(const LatLon& l) const { return frame_.Forward(l.lat, l.lon); }

  // Outer CCW, holes CW (world.hpp); nullopt if the outer ring is degenerate.
  std::optional<Polygon> PolygonOf(const GeoPolygon& geo) const {
    Polygon p;
    p.outer = digital_map::ProjectRing(frame_, geo.outer, true);
    if (p.outer.empty()) return std::nullopt;
    for (const GeoRing& hole : geo.holes) {
      Ring h = digital_map::ProjectRing(frame_, hole, false);
      if (!h.empty()) p.holes.push_back(std::move(h));
    }
    return p;
  }

 private:
  const LocalFrame& frame_;
};

// ---- Crossings (Tag:highway=crossing, Tag:footway=crossing) -----------------------------

// A crossing at every candidate node that lies on a carriageway (a road that is not
// pedestrian): across the widest such road there, as long as its carriageway is wide.
std::vector<std::pair<int64_t, Crossing>> FindCrossings(const Collected& data,
                                                        const Projector& project) {
  std::map<int64_t, LatLon> candidates = data.crossing_nodes;
  candidates.insert(data.crossing_way_nodes.begin(), data.crossing_way_nodes.end());
  // The best road at each candidate: (road index, point index).
  std::map<int64_t, std::pair<size_t, size_t>> best;
  for (size_t r = 0; r < data.roads.size(); ++r) {
    const RawRoad& raw = data.roads[r];
    if (raw.road.kind == RoadKind::kPedestrian) continue;
    for (size_t i = 0; i < raw.node_ids.size(); ++i) {
      if (!candidates.contains(raw.node_ids[i])) continue;
      auto [it, inserted] = best.emplace(raw.node_ids[i], std::make_pair(r, i));
      const RawRoad& other = data.roads[it->second.first];
      if (!inserted && std::make_tuple(-raw.road.carriageway_width(), raw.way_id) <
                           std::make_tuple(-other.road.carriageway_width(), other.way_id)) {
        it->second = {r, i};
      }
    }
  }
  std::vector<std::pair<int64_t, Crossing>> out;
  for (const auto& [node_id, where] : best) {
    const RawRoad& raw = data.roads[where.first];
    const size_t i = where.second;
    const size_t before = i > 0 ? i - 1 : i;
    const size_t after = i + 1 < raw.points.size() ? i + 1 : i;
    const Eigen::Vector2d tangent =
        (project(raw.points[after]) - project(raw.points[before])).normalized();
    Crossing c;
    c.center = project(raw.points[i]);
    c.along = Eigen::Vector2d(-tangent.y(), tangent.x());  // the road's left
    c.length = raw.road.carriageway_width();
    out.emplace_back(node_id, c);
  }
  return out;
}

// The centre of the data read, for a file without a header box and a config without
// bbox or origin.
LatLon DataCentre(const Collected& data) {
  digital_map::LatLonBounds bounds;  // only what is kept counts
  for (const auto& b : data.buildings)
    for (const auto& p : b.parts)
      for (const auto& l : p.outer) bounds.Add(l);
  for (const auto& a : data.areas)
    for (const auto& p : a.parts)
      for (const auto& l : p.outer) bounds.Add(l);
  for (const auto& r : data.roads)
    for (const auto& l : r.points) bounds.Add(l);
  for (const auto& p : data.props) bounds.Add(p.location);
  return bounds.box ? digital_map::Centre(*bounds.box) : LatLon{};
}

}  // namespace

// ---- Tags ------------------------------------------------------------------------------

std::optional<double> ParseLength(std::string_view value) {
  std::string_view s = Trim(value);
  const std::optional<double> number = TakeNumber(s);
  if (!number) return std::nullopt;
  s = Trim(s);
  double metres = 0.0;
  if (s.empty() || s == "m" || s == "metre" || s == "metres" || s == "meter" || s == "meters") {
    metres = *number;
  } else if (s == "ft" || s == "feet") {
    metres = *number * kFoot;
  } else if (s.front() == '\'') {  // 40' or 12'6"
    s = Trim(s.substr(1));
    double inches = 0.0;
    if (!s.empty()) {
      const std::optional<double> in = TakeNumber(s);
      if (!in || Trim(s) != "\"") return std::nullopt;
      inches = *in;
    }
    metres = *number * kFoot + inches * kInch;
  } else {
    return std::nullopt;
  }
  if (!(metres > 0.0)) return std::nullopt;
  return metres;
}

std::optional<RoadKind> RoadKindOf(std::string_view highway) {
  static const std::map<std::string_view, RoadKind> kKinds = {
      {"motorway", RoadKind::kPrimary},
      {"motorway_link", RoadKind::kPrimary},
      {"trunk", RoadKind::kPrimary},
      {"trunk_link", RoadKind::kPrimary},
      {"primary", RoadKind::kPrimary},
      {"primary_link", RoadKind::kPrimary},
      {"secondary", RoadKind::kSecondary},
      {"secondary_link", RoadKind::kSecondary},
      {"tertiary", RoadKind::kTertiary},
      {"tertiary_link", RoadKind::kTertiary},
      {"residential", RoadKind::kResidential},
      {"unclassified", RoadKind::kResidential},
      {"living_street", RoadKind::kResidential},
      {"road", RoadKind::kResidential},
      {"service", RoadKind::kService},
      {"track", RoadKind::kService},
      {"pedestrian", RoadKind::kPedestrian},
      {"footway", RoadKind::kPedestrian},
      {"path", RoadKind::kPedestrian},
      {"steps", RoadKind::kPedestrian},
      {"cycleway", RoadKind::kPedestrian},
      {"bridleway", RoadKind::kPedestrian},
  };
  const auto it = kKinds.find(highway);
  if (it == kKinds.end()) return std::nullopt;
  return it->second;
}

SidewalkSides ParseSidewalk(std::string_view value, RoadKind kind) {
  value = Trim(value);
  if (value == "both" || value == "yes") return {true, true};
  if (value == "left") return {true, false};
  if (value == "right") return {false, true};
  if (value == "no" || value == "none" || value == "separate") return {false, false};
  const bool by_kind = kind == RoadKind::kPrimary || kind == RoadKind::kSecondary ||
                       kind == RoadKind::kTertiary || kind == RoadKind::kResidential;
  return {by_kind, by_kind};
}

int DefaultLanes(RoadKind kind, bool oneway) {
  switch (kind) {
    case RoadKind::kPrimary:
      return oneway ? 2 : 4;
    case RoadKind::kSecondary:
    case RoadKind::kTertiary:
    case RoadKind::kResidential:
      return oneway ? 1 : 2;
    case RoadKind::kService:
    case RoadKind::kPedestrian:
      return 1;
  }
  return 1;
}

double DefaultLaneWidth(RoadKind kind) {
  switch (kind) {
    case RoadKind::kPrimary:
      return 3.5;
    case RoadKind::kSecondary:
      return 3.25;
    case RoadKind::kTertiary:
    case RoadKind::kResidential:
      return 3.0;
    case RoadKind::kService:
      return 3.5;  // one lane for both directions
    case RoadKind::kPedestrian:
      return 2.5;
  }
  return 3.0;
}

double SeededHeight(const OsmConfig& config, uint64_t source_id) {
  const uint64_t span =
      static_cast<uint64_t>(std::max(0, config.max_seeded_levels - config.min_seeded_levels)) + 1;
  const uint64_t h = base::SplitMix64(config.seed ^ base::SplitMix64(source_id));
  return static_cast<double>(config.min_seeded_levels + static_cast<int>(h % span)) *
         config.level_height;
}

// ---- Config ----------------------------------------------------------------------------

std::string Validate(const OsmConfig& config) {
  std::string errors;
  auto check = [&errors](bool ok, const std::string& field, double value,
                         const std::string& constraint) {
    if (!ok) errors += base::Violation(field, value, constraint) + "\n";
  };
  if (config.file.empty()) errors += "file is empty. Violated constraint: file names an OSM file\n";
  auto latitude = [&check](const std::string& field, double v) {
    check(std::isfinite(v) && v >= -90.0 && v <= 90.0, field, v, "-90 <= " + field + " <= 90");
  };
  auto longitude = [&check](const std::string& field, double v) {
    check(std::isfinite(v) && v >= -180.0 && v <= 180.0, field, v, "-180 <= " + field + " <= 180");
  };
  if (config.bbox) {
    const LatLonBox& b = *config.bbox;
    latitude("bbox.min_lat", b.min_lat);
    latitude("bbox.max_lat", b.max_lat);
    longitude("bbox.min_lon", b.min_lon);
    longitude("bbox.max_lon", b.max_lon);
    check(b.min_lat < b.max_lat, "bbox.min_lat", b.min_lat,
          "bbox.min_lat < bbox.max_lat (" + Number(b.max_lat) + ")");
    check(b.min_lon < b.max_lon, "bbox.min_lon", b.min_lon,
          "bbox.min_lon < bbox.max_lon (" + Number(b.max_lon) + ")");
  }
  if (config.origin) {
    latitude("origin.lat", config.origin->lat);
    longitude("origin.lon", config.origin->lon);
  }
  check(std::isfinite(config.level_height) && config.level_height > 0.0, "level_height",
        config.level_height, "level_height > 0");
  check(config.min_seeded_levels >= 1, "min_seeded_levels", config.min_seeded_levels,
        "min_seeded_levels >= 1");
  check(config.max_seeded_levels >= config.min_seeded_levels, "max_seeded_levels",
        config.max_seeded_levels,
        "max_seeded_levels >= min_seeded_levels (" + Number(config.min_seeded_levels) + ")");
  check(std::isfinite(config.sidewalk_width) && config.sidewalk_width > 0.0, "sidewalk_width",
        config.sidewalk_width, "sidewalk_width > 0");
  check(config.kerb_height >= 0.10 && config.kerb_height <= 0.15, "kerb_height", config.kerb_height,
        "0.10 <= kerb_height <= 0.15");
  return errors;
}

// ---- Loading ---------------------------------------------------------------------------

WorldDescription LoadOsmWorld(const OsmConfig& config) {
  if (const std::string e = Validate(config); !e.empty()) throw std::invalid_argument(e);
  const digital_map::OsmData file = digital_map::ReadOsmFile(config.file);
  Collected data = Interpret(file, config);

  std::optional<LatLon> found =
      digital_map::FrameOrigin(config.origin, config.bbox, file.header_box);
  const LatLon origin = found ? *found : DataCentre(data);
  const LocalFrame frame(origin.lat, origin.lon);
  const Projector project(frame);

  WorldDescription world;
  world.name =
      !config.name.empty() ? config.name : std::filesystem::path(config.file).filename().string();
  world.georeference.latitude = origin.lat;
  world.georeference.longitude = origin.lon;
  world.georeference.projection = frame.projection();
  world.georeference.attribution = "© OpenStreetMap contributors";

  const Rect clip = digital_map::LocalBox(frame, config.bbox);  // the box in metres, or all
  Rect extent;  // of what is kept, the bounds without a box

  uint32_t next_id = 1;
  auto take_id = [&next_id] {
    if (next_id >= kDynamicInstanceBase) {
      throw std::runtime_error("LoadOsmWorld: more objects than static instance ids");
    }
    return next_id++;
  };
  std::sort(data.buildings.begin(), data.buildings.end(),
            [&](const RawBuilding& a, const RawBuilding& b) {
              return digital_map::OsmIdOrder(a.osm_id, b.osm_id);
            });
  for (const RawBuilding& raw : data.buildings) {
    for (const GeoPolygon& part : raw.parts) {
      std::optional<Polygon> polygon = project.PolygonOf(part);
      if (!polygon || !clip.Contains(Centroid(polygon->outer))) continue;
      Building b;
      b.id = take_id();
      b.source_id = SourceId(raw.osm_id);
      for (const auto& p : polygon->outer) extent.Add(p);
      b.footprint = std::move(*polygon);
      b.height = raw.height;
      b.height_from_tags = raw.height_from_tags;
      world.buildings.push_back(std::move(b));
    }
  }

  std::vector<size_t> road_order(data.roads.size());
  for (size_t i = 0; i < road_order.size(); ++i) road_order[i] = i;
  std::sort(road_order.begin(), road_order.end(),
            [&](size_t a, size_t b) { return data.roads[a].way_id < data.roads[b].way_id; });
  for (const size_t r : road_order) {
    const RawRoad& raw = data.roads[r];
    std::vector<Eigen::Vector2d> line;
    line.reserve(raw.points.size());
    for (const auto& l : raw.points) line.push_back(project(l));
    for (auto& piece : ClipPolyline(line, clip)) {
      if (Length(piece) < 1e-6) continue;
      Road road = raw.road;
      road.id = take_id();
      for (const auto& p : piece) extent.Add(p);
      road.centerline = std::move(piece);
      world.roads.push_back(std::move(road));
    }
  }

  std::sort(data.areas.begin(), data.areas.end(), [&](const RawArea& a, const RawArea& b) {
    return digital_map::OsmIdOrder(a.osm_id, b.osm_id);
  });
  for (const RawArea& raw : data.areas) {
    for (const GeoPolygon& part : raw.parts) {
      std::optional<Polygon> polygon = project.PolygonOf(part);
      if (!polygon || !clip.Contains(Centroid(polygon->outer))) continue;
      Area a;
      a.id = take_id();
      for (const auto& p : polygon->outer) extent.Add(p);
      a.polygon = std::move(*polygon);
      a.surface = raw.surface;
      world.areas.push_back(std::move(a));
    }
  }

  for (auto& [node_id, crossing] : FindCrossings(data, project)) {
    if (!clip.Contains(crossing.center)) continue;
    crossing.id = take_id();
    extent.Add(crossing.center);
    world.crossings.push_back(crossing);
  }

  std::sort(data.props.begin(), data.props.end(),
            [](const RawProp& a, const RawProp& b) { return a.node_id < b.node_id; });
  for (const RawProp& raw : data.props) {
    const Eigen::Vector2d p = project(raw.location);
    if (!clip.Contains(p)) continue;
    Prop prop = raw.prop;
    prop.id = take_id();
    prop.position = p;
    extent.Add(p);
    world.props.push_back(prop);
  }

  if (config.bbox) {
    world.min = clip.min;
    world.max = clip.max;
  } else if (extent.Valid()) {
    world.min = extent.min;
    world.max = extent.max;
  }
  return world;
}

}  // namespace navgraph::sim
