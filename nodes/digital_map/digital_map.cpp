#include "digital_map/digital_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "digital_map/geometry.hpp"
#include "digital_map/osm_file.hpp"
#include "navgraph/base/violation.hpp"

namespace navgraph::digital_map {

std::optional<LatLon> FrameOrigin(const std::optional<LatLon>& origin,
                                  const std::optional<LatLonBox>& bbox,
                                  const std::optional<LatLonBox>& header_box) {
  if (origin) return origin;
  if (bbox) return Centre(*bbox);
  if (header_box) return Centre(*header_box);
  return std::nullopt;
}

LatLon Centre(const LatLonBox& box) {
  return {(box.min_lat + box.max_lat) / 2, (box.min_lon + box.max_lon) / 2};
}

Bounds LocalBox(const LocalFrame& frame, const std::optional<LatLonBox>& box) {
  Bounds out;
  if (!box) {
    out.min = Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity());
    out.max = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    return out;
  }
  for (const double lat : {box->min_lat, box->max_lat})
    for (const double lon : {box->min_lon, box->max_lon}) out.Add(frame.Forward(lat, lon));
  return out;
}

Ring ProjectRing(const LocalFrame& frame, const std::vector<LatLon>& geo, bool ccw) {
  Ring ring;
  ring.reserve(geo.size());
  for (const LatLon& l : geo) ring.push_back(frame.Forward(l.lat, l.lon));
  if (ring.size() < 3) return {};
  const double a = SignedArea(ring);
  if (std::abs(a) < 1e-9) return {};
  if ((a > 0.0) != ccw) std::reverse(ring.begin(), ring.end());
  return ring;
}

bool IsStreet(std::string_view highway) {
  static constexpr std::string_view kNotStreets[] = {
      "",         "platform",  "bus_stop",     "elevator",        "proposed", "construction",
      "razed",    "abandoned", "disused",      "traffic_signals", "crossing", "street_lamp",
      "services", "rest_area", "emergency_bay"};
  return std::find(std::begin(kNotStreets), std::end(kNotStreets), highway) ==
         std::end(kNotStreets);
}

std::string Validate(const DigitalMapConfig& config) {
  std::ostringstream errors;
  if (config.file.empty()) base::AddViolation(errors, "file", "\"\"", "a file is given");
  auto check_lat_lon = [&](const std::string& name, double lat, double lon) {
    if (!(std::isfinite(lat) && std::abs(lat) <= 90.0))
      base::AddViolation(errors, name + ".lat", lat, "-90 <= lat <= 90");
    if (!(std::isfinite(lon) && std::abs(lon) <= 180.0))
      base::AddViolation(errors, name + ".lon", lon, "-180 <= lon <= 180");
  };
  if (config.origin) check_lat_lon("origin", config.origin->lat, config.origin->lon);
  if (config.bbox) {
    const LatLonBox& b = *config.bbox;
    check_lat_lon("bbox.min", b.min_lat, b.min_lon);
    check_lat_lon("bbox.max", b.max_lat, b.max_lon);
    if (!(b.min_lat < b.max_lat))
      base::AddViolation(errors, "bbox.min_lat", b.min_lat, "min_lat < max_lat");
    if (!(b.min_lon < b.max_lon))
      base::AddViolation(errors, "bbox.min_lon", b.min_lon, "min_lon < max_lon");
  }
  return errors.str();
}

DigitalMap LoadDigitalMap(const DigitalMapConfig& config) {
  if (const std::string e = Validate(config); !e.empty()) throw std::invalid_argument(e);
  OsmReadOptions options;
  options.area_keys = {"building"};
  OsmData data = ReadOsmFile(config.file, options);

  std::optional<LatLon> origin = FrameOrigin(config.origin, config.bbox, data.header_box);
  if (!origin) origin = Centre(DataBox(data).value_or(LatLonBox{}));  // the data's centre
  const LocalFrame frame(origin->lat, origin->lon);

  DigitalMap map;
  map.source = config.file;
  map.origin = *origin;
  map.projection = frame.projection();

  const Bounds clip = LocalBox(frame, config.bbox);
  Bounds extent;

  std::sort(data.areas.begin(), data.areas.end(),
            [](const OsmArea& a, const OsmArea& b) { return OsmIdOrder(a.id, b.id); });
  for (const OsmArea& area : data.areas) {
    const std::string_view building = area.tags["building"];
    if (building.empty() || building == "no") continue;
    for (const GeoPolygon& part : area.parts) {
      MapBuilding b;
      b.osm_id = area.id;
      b.outer = ProjectRing(frame, part.outer, true);
      if (b.outer.empty() || !clip.Contains(Centroid(b.outer))) continue;
      for (const GeoRing& hole : part.holes) {
        Ring h = ProjectRing(frame, hole, false);
        if (!h.empty()) b.holes.push_back(std::move(h));
      }
      for (const auto& p : b.outer) extent.Add(p);
      map.buildings.push_back(std::move(b));
    }
  }
  if (map.buildings.empty()) {
    throw std::runtime_error("OSM file '" + config.file + "' holds no building" +
                             (config.bbox ? " inside the box" : "") +
                             " (a digital map needs building=* footprints)");
  }

  std::sort(data.ways.begin(), data.ways.end(),
            [](const OsmWay& a, const OsmWay& b) { return a.id < b.id; });
  for (const OsmWay& way : data.ways) {
    const std::string_view highway = way.tags["highway"];
    if (!IsStreet(highway) || IsYes(way.tags["area"])) continue;
    MapStreet s;
    s.osm_id = way.id;
    s.highway = highway;
    s.name = way.tags["name"];
    const std::string_view oneway = way.tags["oneway"];
    s.oneway = IsYes(oneway) || oneway == "-1" || way.tags["junction"] == "roundabout";
    bool inside = false;
    for (const LatLon& l : way.points) {
      s.centerline.push_back(frame.Forward(l.lat, l.lon));
      inside = inside || clip.Contains(s.centerline.back());
    }
    if (!inside) continue;
    if (oneway == "-1") std::reverse(s.centerline.begin(), s.centerline.end());
    for (const auto& p : s.centerline) extent.Add(p);
    map.streets.push_back(std::move(s));
  }

  if (config.bbox) {
    map.min = clip.min;
    map.max = clip.max;
  } else {
    map.min = extent.min;
    map.max = extent.max;
  }
  return map;
}

}  // namespace navgraph::digital_map
