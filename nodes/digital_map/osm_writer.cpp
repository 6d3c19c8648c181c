#include "digital_map/osm_writer.hpp"

#include <cstdint>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "navgraph/base/atomic_file.hpp"

namespace navgraph::digital_map {
namespace {

// XML attribute text: & < > " escaped.
std::string Escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Degrees(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7f", v);
  return buf;
}

class Writer {
 public:
  explicit Writer(const DigitalMap& map) : frame_(map.origin.lat, map.origin.lon) {}

  // A node per vertex; returns the ids.
  std::vector<int64_t> Nodes(const std::vector<Eigen::Vector2d>& points) {
    std::vector<int64_t> ids;
    ids.reserve(points.size());
    for (const Eigen::Vector2d& p : points) {
      const Eigen::Vector2d ll = frame_.Inverse(p);
      nodes_ << "  <node id=\"" << next_node_ << "\" version=\"1\" lat=\"" << Degrees(ll.x())
             << "\" lon=\"" << Degrees(ll.y()) << "\"/>\n";
      ids.push_back(next_node_++);
    }
    return ids;
  }

  // A way through the nodes (closed: back to the first), with its tags.
  int64_t Way(const std::vector<int64_t>& nodes, bool closed,
              const std::vector<std::pair<std::string, std::string>>& tags) {
    const int64_t id = next_way_++;
    ways_ << "  <way id=\"" << id << "\" version=\"1\">\n";
    for (const int64_t n : nodes) ways_ << "    <nd ref=\"" << n << "\"/>\n";
    if (closed && !nodes.empty()) ways_ << "    <nd ref=\"" << nodes.front() << "\"/>\n";
    Tags(ways_, tags);
    ways_ << "  </way>\n";
    return id;
  }

  void Multipolygon(int64_t outer, const std::vector<int64_t>& inner,
                    const std::vector<std::pair<std::string, std::string>>& tags) {
    relations_ << "  <relation id=\"" << next_relation_++ << "\" version=\"1\">\n"
               << "    <member type=\"way\" ref=\"" << outer << "\" role=\"outer\"/>\n";
    for (const int64_t w : inner)
      relations_ << "    <member type=\"way\" ref=\"" << w << "\" role=\"inner\"/>\n";
    Tags(relations_, tags);
    relations_ << "  </relation>\n";
  }

  std::string Text(const DigitalMap& map) {
    std::ostringstream out;
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        << "<osm version=\"0.6\" generator=\"navgraph\">\n";
    if (map.min.x() <= map.max.x() && map.min.y() <= map.max.y()) {
      // The box of the local bounds' corners (the frame is conformal, not axis-aligned in
      // degrees: take every corner).
      double lat0 = 90, lat1 = -90, lon0 = 180, lon1 = -180;
      for (const double x : {map.min.x(), map.max.x()}) {
        for (const double y : {map.min.y(), map.max.y()}) {
          const Eigen::Vector2d ll = frame_.Inverse({x, y});
          lat0 = std::min(lat0, ll.x());
          lat1 = std::max(lat1, ll.x());
          lon0 = std::min(lon0, ll.y());
          lon1 = std::max(lon1, ll.y());
        }
      }
      out << "  <bounds minlat=\"" << Degrees(lat0) << "\" minlon=\"" << Degrees(lon0)
          << "\" maxlat=\"" << Degrees(lat1) << "\" maxlon=\"" << Degrees(lon1) << "\"/>\n";
    }
    out << nodes_.str() << ways_.str() << relations_.str() << "</osm>\n";
    return out.str();
  }

 private:
  static void Tags(std::ostringstream& out,
                   const std::vector<std::pair<std::string, std::string>>& tags) {
    for (const auto& [k, v] : tags)
      out << "    <tag k=\"" << Escape(k) << "\" v=\"" << Escape(v) << "\"/>\n";
  }

  LocalFrame frame_;
  std::ostringstream nodes_, ways_, relations_;
  int64_t next_node_ = 1, next_way_ = 1, next_relation_ = 1;
};

}  // namespace

std::string ToOsmXml(const DigitalMap& map) {
  Writer w(map);
  for (const MapBuilding& b : map.buildings) {
    const std::vector<std::pair<std::string, std::string>> tags = {{"building", "yes"}};
    if (b.holes.empty()) {
      w.Way(w.Nodes(b.outer), true, tags);
      continue;
    }
    const int64_t outer = w.Way(w.Nodes(b.outer), true, {});
    std::vector<int64_t> inner;
    for (const Ring& hole : b.holes) inner.push_back(w.Way(w.Nodes(hole), true, {}));
    w.Multipolygon(outer, inner, {{"type", "multipolygon"}, {"building", "yes"}});
  }
  for (const MapStreet& s : map.streets) {
    std::vector<std::pair<std::string, std::string>> tags = {{"highway", s.highway}};
    if (!s.name.empty()) tags.emplace_back("name", s.name);
    if (s.oneway) tags.emplace_back("oneway", "yes");
    w.Way(w.Nodes(s.centerline), false, tags);
  }
  return w.Text(map);
}

void WriteOsmFile(const DigitalMap& map, const std::string& path) {
  const std::string text = ToOsmXml(map);
  if (const auto failure = base::WriteFileAtomically(path, text))
    throw std::runtime_error("WriteOsmFile: " + failure->message());
}

}  // namespace navgraph::digital_map
