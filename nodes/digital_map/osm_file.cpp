#include "digital_map/osm_file.hpp"

// GCC 12 misreads osmium's set_user(strlen) on an inlined empty user name as an overread
// (-Wstringop-overread, a false positive): silenced for osmium's headers only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-overread"
#endif
#include <osmium/area/assembler.hpp>
#include <osmium/area/multipolygon_manager.hpp>
#include <osmium/handler.hpp>
#include <osmium/handler/node_locations_for_ways.hpp>
#include <osmium/index/map/flex_mem.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/tags/tags_filter.hpp>
#include <osmium/thread/pool.hpp>
#include <osmium/visitor.hpp>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace navgraph::digital_map {
namespace {

LatLon ToLatLon(const osmium::Location& l) { return {l.lat(), l.lon()}; }

OsmTags TagsOf(const osmium::TagList& tags) {
  OsmTags out;
  out.items.reserve(tags.size());
  for (const osmium::Tag& t : tags) out.items.emplace_back(t.key(), t.value());
  return out;
}

GeoRing RingOf(const osmium::NodeRefList& ring) {
  GeoRing out;
  out.reserve(ring.size());
  osmium::Location last;
  for (const osmium::NodeRef& n : ring) {
    if (!out.empty() && last == n.location()) continue;
    last = n.location();
    out.push_back(ToLatLon(n.location()));
  }
  if (out.size() > 1 && out.front().lat == out.back().lat && out.front().lon == out.back().lon)
    out.pop_back();  // rings are not closed
  return out;
}

// Collects the objects in one pass (the second of the two: relations were read by the
// MultipolygonManager in the first).
class Collector : public osmium::handler::Handler {
 public:
  explicit Collector(OsmData& data) : data_(data) {}

  void node(const osmium::Node& node) {
    ++data_.objects;
    if (!node.location().valid() || node.tags().empty()) return;
    data_.nodes.push_back({node.id(), ToLatLon(node.location()), TagsOf(node.tags())});
  }

  void way(const osmium::Way& way) {
    ++data_.objects;
    if (way.tags().empty()) return;
    OsmWay out;
    out.id = way.id();
    osmium::Location last;
    for (const osmium::NodeRef& n : way.nodes()) {
      if (!n.location().valid()) continue;  // a node the extract lacks
      if (!out.points.empty() && last == n.location()) continue;
      last = n.location();
      out.points.push_back(ToLatLon(n.location()));
      out.node_ids.push_back(n.ref());
    }
    if (out.points.size() < 2) return;
    out.tags = TagsOf(way.tags());
    data_.ways.push_back(std::move(out));
  }

  void relation(const osmium::Relation&) { ++data_.objects; }

  void area(const osmium::Area& area) {
    OsmArea out;
    out.id = area.from_way() ? area.orig_id() : -area.orig_id();
    for (const osmium::OuterRing& outer : area.outer_rings()) {
      GeoPolygon p;
      p.outer = RingOf(outer);
      for (const osmium::InnerRing& inner : area.inner_rings(outer))
        p.holes.push_back(RingOf(inner));
      out.parts.push_back(std::move(p));
    }
    out.tags = TagsOf(area.tags());
    data_.areas.push_back(std::move(out));
  }

 private:
  OsmData& data_;
};

void CheckReadable(const std::string& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    throw std::runtime_error("OSM file '" + file + "' does not exist");
  }
  if (std::filesystem::is_directory(file, ec)) {
    throw std::runtime_error("OSM file '" + file + "' is a directory");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("OSM file '" + file + "' cannot be opened for reading");
}

}  // namespace

OsmData ReadOsmFile(const std::string& path, const OsmReadOptions& options) {
  CheckReadable(path);
  OsmData data;
  Collector collector(data);
  using Index = osmium::index::map::FlexMem<osmium::unsigned_object_id_type, osmium::Location>;
  try {
    // Our own decoding pool rather than osmium's process-wide one: no threads outlive
    // the call.
    osmium::thread::Pool pool(1);
    const osmium::io::File file(path);
    // Pass 1: the multipolygon relations and the ways they need (osmium's
    // MultipolygonManager); pass 2: everything, with node locations on the ways.
    osmium::area::Assembler::config_type assembler_config;
    osmium::TagsFilter filter{false};
    for (const std::string& key : options.area_keys) {
      filter.add_rule(true, osmium::TagMatcher{key});
    }
    osmium::area::MultipolygonManager<osmium::area::Assembler> manager{assembler_config, filter};
    {
      osmium::io::Reader relations(file, osmium::osm_entity_bits::relation, pool);
      osmium::apply(relations, manager);
      relations.close();
    }
    manager.prepare_for_lookup();

    Index index;
    osmium::handler::NodeLocationsForWays<Index> locations{index};
    locations.ignore_errors();  // extracts cut ways at their border: keep what is there
    osmium::io::Reader reader(file, osmium::osm_entity_bits::object, pool);
    if (const osmium::Box box = reader.header().box(); box.valid()) {
      data.header_box = LatLonBox{box.bottom_left().lat(), box.bottom_left().lon(),
                                  box.top_right().lat(), box.top_right().lon()};
    }
    osmium::apply(reader, locations, collector,
                  manager.handler([&collector](osmium::memory::Buffer&& buffer) {
                    osmium::apply(buffer, collector);
                  }));
    reader.close();
  } catch (const std::exception& e) {
    throw std::runtime_error("OSM file '" + path + "': " + e.what());
  }
  if (data.objects == 0) {
    throw std::runtime_error("OSM file '" + path +
                             "' holds no OSM nodes, ways or relations (is it an OSM file?)");
  }
  return data;
}

void LatLonBounds::Add(const LatLon& l) {
  if (!box) {
    box = LatLonBox{l.lat, l.lon, l.lat, l.lon};
    return;
  }
  box->min_lat = std::min(box->min_lat, l.lat);
  box->min_lon = std::min(box->min_lon, l.lon);
  box->max_lat = std::max(box->max_lat, l.lat);
  box->max_lon = std::max(box->max_lon, l.lon);
}

std::optional<LatLonBox> DataBox(const OsmData& data) {
  LatLonBounds bounds;
  for (const OsmNode& n : data.nodes) bounds.Add(n.location);
  for (const OsmWay& w : data.ways)
    for (const LatLon& l : w.points) bounds.Add(l);
  for (const OsmArea& a : data.areas)
    for (const GeoPolygon& p : a.parts)
      for (const LatLon& l : p.outer) bounds.Add(l);
  return bounds.box;
}

}  // namespace navgraph::digital_map
