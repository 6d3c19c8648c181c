#include "sim/world/route.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <queue>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "navgraph/base/violation.hpp"
#include "sim/world/geometry2d.hpp"

namespace navgraph::sim {
namespace {

using Vec = Eigen::Vector2d;

std::string Point(const Vec& p) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "(%.1f, %.1f)", p.x(), p.y());
  return buf;
}

double Cross(const Vec& a, const Vec& b) { return a.x() * b.y() - a.y() * b.x(); }

// The road graph: centerline vertices joined within a tolerance.
struct Graph {
  struct Edge {
    int to;
    double length;
    int road;
  };
  std::vector<Vec> node;
  std::vector<std::vector<Edge>> adj;
  struct Segment {
    int u, v, road;
  };
  std::vector<Segment> segments;  // one per centerline segment, in road order

  int AddNode(const Vec& p) {
    node.push_back(p);
    adj.emplace_back();
    return static_cast<int>(node.size()) - 1;
  }
  void AddEdge(int u, int v, int road, bool both) {
    const double l = (node[u] - node[v]).norm();
    adj[u].push_back({v, l, road});
    if (both) adj[v].push_back({u, l, road});
  }
};

// Builds the nodes and segments (no adjacency yet) of the world's roads.
Graph BuildNodes(const WorldDescription& w, double tol) {
  Graph g;
  std::map<std::pair<long, long>, std::vector<int>> cells;
  const double cell = std::max(tol, 1e-6);
  auto find_or_add = [&](const Vec& p) {
    const long cx = static_cast<long>(std::floor(p.x() / cell));
    const long cy = static_cast<long>(std::floor(p.y() / cell));
    int best = -1;
    double best_d = tol;
    for (long dx = -1; dx <= 1; ++dx) {
      for (long dy = -1; dy <= 1; ++dy) {
        auto it = cells.find({cx + dx, cy + dy});
        if (it == cells.end()) continue;
        for (int n : it->second) {
          const double d = (g.node[n] - p).norm();
          if (d <= best_d) best = n, best_d = d;
        }
      }
    }
    if (best >= 0) return best;
    const int n = g.AddNode(p);
    cells[{cx, cy}].push_back(n);
    return n;
  };
  for (size_t r = 0; r < w.roads.size(); ++r) {
    const auto& line = w.roads[r].centerline;
    int prev = -1;
    for (const Vec& p : line) {
      const int n = find_or_add(p);
      if (prev >= 0 && prev != n) g.segments.push_back({prev, n, static_cast<int>(r)});
      prev = n;
    }
  }
  return g;
}

struct Snap {
  int segment = -1;
  double t = 0.0;
  Vec point = Vec::Zero();
  double distance = 0.0;
};

Snap SnapToRoads(const Graph& g, const Vec& p) {
  Snap best;
  best.distance = std::numeric_limits<double>::infinity();
  for (size_t s = 0; s < g.segments.size(); ++s) {
    double t = 0.0;
    const Vec& a = g.node[g.segments[s].u];
    const Vec& b = g.node[g.segments[s].v];
    const double d = geom::PointSegmentDistance(p, a, b, &t);
    if (d < best.distance) best = {static_cast<int>(s), t, a + t * (b - a), d};
  }
  return best;
}

// Dijkstra from src to dst; the nodes and the road of each edge, or empty.
std::pair<std::vector<int>, std::vector<int>> ShortestPath(const Graph& g, int src, int dst) {
  const size_t n = g.node.size();
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int> prev(n, -1), prev_road(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[src] = 0.0;
  queue.push({0.0, src});
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > dist[u]) continue;
    if (u == dst) break;
    for (const auto& e : g.adj[u]) {
      const double nd = d + e.length;
      if (nd < dist[e.to]) {
        dist[e.to] = nd, prev[e.to] = u, prev_road[e.to] = e.road;
        queue.push({nd, e.to});
      }
    }
  }
  if (!std::isfinite(dist[dst])) return {};
  std::vector<int> nodes{dst}, roads;
  for (int v = dst; v != src; v = prev[v]) {
    nodes.push_back(prev[v]);
    roads.push_back(prev_road[v]);
  }
  std::reverse(nodes.begin(), nodes.end());
  std::reverse(roads.begin(), roads.end());
  return {nodes, roads};
}

double AutoOffset(const Road& r) {
  if (r.lanes >= 3 || (r.oneway && r.lanes >= 2)) {
    return 0.5 * r.carriageway_width() - 0.5 * r.lane_width;
  }
  if (r.lanes == 2) return r.lane_width / 6.0;
  return 0.0;
}

// A point of the offset path; fixed points (of U-turns) are not rounded.
struct PathPoint {
  Vec p;
  bool fixed = false;
};

// The "bulb" U-turn from heading +x at y = -o to heading -x at y = +o: a right arc of angle
// phi, a left arc of pi + 2 phi and a right arc of phi, radius r, with phi such that the
// lateral shift is 2 o. Points in the local frame, starting at (0, -o).
std::vector<Vec> Bulb(double o, double r, double step) {
  auto trace = [&](double phi, std::vector<Vec>* out) {
    Vec p(0.0, -o);
    double h = 0.0;
    const double ds = std::min(step, 0.05 * r);
    auto arc = [&](double angle, double k) {
      const int n = std::max(1, static_cast<int>(std::ceil(angle * r / ds)));
      const double a = angle / n;
      for (int i = 0; i < n; ++i) {
        // Exact chord of an arc of turn a.
        const double chord = 2.0 * r * std::sin(0.5 * a);
        const double mid = h + k * 0.5 * a;
        p += chord * Vec(std::cos(mid), std::sin(mid));
        h += k * a;
        if (out != nullptr) out->push_back(p);
      }
    };
    if (out != nullptr) out->push_back(p);
    arc(phi, -1.0);
    arc(M_PI + 2.0 * phi, 1.0);
    arc(phi, -1.0);
    return p.y() - (-o);
  };
  double lo = 0.0, hi = 0.5 * M_PI;
  if (2.0 * o >= 2.0 * r) {
    // Wide enough for a semicircle of radius o.
    std::vector<Vec> out;
    const int n = std::max(2, static_cast<int>(std::ceil(M_PI * o / step)));
    for (int i = 0; i <= n; ++i) {
      const double a = -0.5 * M_PI + M_PI * i / n;
      out.emplace_back(o * std::cos(a), o * std::sin(a));
    }
    return out;
  }
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (trace(mid, nullptr) > 2.0 * o)
      lo = mid;
    else
      hi = mid;
  }
  std::vector<Vec> out;
  trace(0.5 * (lo + hi), &out);
  return out;
}

std::vector<PathPoint> OffsetPath(const std::vector<Vec>& pts, const std::vector<double>& off,
                                  const RouteOptions& o) {
  // pts: centerline path (no repeated points); off[k]: offset of segment k (right > 0).
  const size_t m = pts.size() - 1;
  std::vector<Vec> d(m), n(m);
  for (size_t k = 0; k < m; ++k) {
    d[k] = (pts[k + 1] - pts[k]).normalized();
    n[k] = Vec(d[k].y(), -d[k].x());
  }
  std::vector<PathPoint> out{{pts[0] + off[0] * n[0], false}};
  for (size_t k = 0; k + 1 < m; ++k) {
    const Vec& a = pts[k + 1];
    const double c = d[k].dot(d[k + 1]), s = Cross(d[k], d[k + 1]);
    if (c < -0.985) {
      // Reversal: a bulb U-turn whose farthest point is the reversal vertex.
      const double oo = 0.5 * (off[k] + off[k + 1]);
      const double sign = oo >= 0.0 ? 1.0 : -1.0;
      std::vector<Vec> bulb = Bulb(std::abs(oo), o.uturn_radius, o.spacing);
      double xmax = 0.0;
      for (const Vec& q : bulb) xmax = std::max(xmax, q.x());
      const Vec l(-d[k].y(), d[k].x());
      for (const Vec& q : bulb)
        out.push_back({a + d[k] * (q.x() - xmax) + l * (sign * q.y()), true});
      continue;
    }
    if (std::abs(s) < 1e-3 && c > 0.0) {
      if (std::abs(off[k] - off[k + 1]) < 1e-6) {
        out.push_back({a + off[k] * n[k], false});
      } else {
        // A gentle lateral shift between roads of different offsets.
        const double half = 5.0 * std::abs(off[k] - off[k + 1]);
        out.push_back({a + off[k] * n[k] - half * d[k], false});
        out.push_back({a + off[k + 1] * n[k + 1] + half * d[k + 1], false});
      }
      continue;
    }
    // Miter: the offset lines meet.
    const Vec p0 = a + off[k] * n[k], p1 = a + off[k + 1] * n[k + 1];
    const double t = Cross(p1 - p0, d[k + 1]) / Cross(d[k], d[k + 1]);
    out.push_back({p0 + t * d[k], false});
  }
  out.push_back({pts[m] + off[m - 1] * n[m - 1], false});
  return out;
}

// Rounds the corners with arcs and samples everything at `spacing`.
std::vector<Vec> RoundAndSample(const std::vector<PathPoint>& path, const RouteOptions& o) {
  // Corner geometry first: for each vertex the tangent points and the arc.
  struct Corner {
    Vec t1, t2, c;
    double r = 0.0, angle = 0.0;  // angle signed (left > 0)
    bool round = false;
  };
  const size_t n = path.size();
  std::vector<Corner> corners(n);
  for (size_t i = 1; i + 1 < n; ++i) {
    if (path[i].fixed) continue;
    const Vec in = path[i].p - path[i - 1].p, out = path[i + 1].p - path[i].p;
    const double lin = in.norm(), lout = out.norm();
    if (lin < 1e-9 || lout < 1e-9) continue;
    const Vec di = in / lin, dout = out / lout;
    const double angle = std::atan2(Cross(di, dout), di.dot(dout));
    if (std::abs(angle) < 1e-4) continue;
    const double tan_half = std::tan(0.5 * std::abs(angle));
    const double avail_in = (i - 1 == 0 || path[i - 1].fixed) ? lin : 0.5 * lin;
    const double avail_out = (i + 1 == n - 1 || path[i + 1].fixed) ? lout : 0.5 * lout;
    double r = o.corner_radius;
    if (r * tan_half > std::min(avail_in, avail_out)) r = std::min(avail_in, avail_out) / tan_half;
    Corner& c = corners[i];
    c.r = r;
    c.angle = angle;
    c.t1 = path[i].p - di * (r * tan_half);
    c.t2 = path[i].p + dout * (r * tan_half);
    const Vec left(-di.y(), di.x());
    c.c = c.t1 + left * (angle > 0 ? r : -r);
    c.round = true;
  }
  std::vector<Vec> out;
  auto line_to = [&](const Vec& q) {
    if (out.empty()) {
      out.push_back(q);
      return;
    }
    const Vec p = out.back();
    const double len = (q - p).norm();
    if (len < 1e-9) return;
    const int k = std::max(1, static_cast<int>(std::ceil(len / o.spacing)));
    for (int j = 1; j <= k; ++j) out.push_back(p + (q - p) * (static_cast<double>(j) / k));
  };
  for (size_t i = 0; i < n; ++i) {
    const Corner& c = corners[i];
    if (!c.round) {
      line_to(path[i].p);
      continue;
    }
    line_to(c.t1);
    const Vec r0 = c.t1 - c.c;
    const int k = std::max(1, static_cast<int>(std::ceil(std::abs(c.angle) * c.r / o.spacing)));
    for (int j = 1; j <= k; ++j) {
      const double a = c.angle * j / k;
      const Vec rj(std::cos(a) * r0.x() - std::sin(a) * r0.y(),
                   std::sin(a) * r0.x() + std::cos(a) * r0.y());
      out.push_back(c.c + rj);
    }
  }
  return out;
}

std::string CheckOptions(const RouteOptions& o) {
  using base::Violation;
  if (!(o.join_tolerance >= 0.0))
    return Violation("join_tolerance", o.join_tolerance, "join_tolerance >= 0");
  if (!(o.snap_distance > 0.0))
    return Violation("snap_distance", o.snap_distance, "snap_distance > 0");
  if (!(o.corner_radius >= o.min_radius))
    return Violation("corner_radius", o.corner_radius, "corner_radius >= min_radius");
  if (!(o.min_radius > 0.0)) return Violation("min_radius", o.min_radius, "min_radius > 0");
  if (!(o.uturn_radius > 0.0)) return Violation("uturn_radius", o.uturn_radius, "uturn_radius > 0");
  if (!(o.spacing > 0.0 && o.spacing <= 10.0))
    return Violation("spacing", o.spacing, "0 < spacing <= 10");
  if (std::isinf(o.lateral_offset))
    return Violation("lateral_offset", o.lateral_offset, "finite or NaN");
  return "";
}

}  // namespace

std::vector<Eigen::Vector2d> StreetRoute(const WorldDescription& world,
                                         std::span<const Eigen::Vector2d> waypoints,
                                         const RouteOptions& options) {
  if (const std::string e = CheckOptions(options); !e.empty()) {
    throw std::invalid_argument("StreetRoute: " + e);
  }
  if (waypoints.size() < 2) {
    throw std::invalid_argument("StreetRoute: need at least 2 waypoints, got " +
                                std::to_string(waypoints.size()));
  }
  Graph g = BuildNodes(world, options.join_tolerance);
  if (g.segments.empty()) throw std::invalid_argument("StreetRoute: the world has no roads");

  // Snap the waypoints; each becomes a node splitting its segment.
  std::vector<Snap> snaps;
  for (size_t i = 0; i < waypoints.size(); ++i) {
    const Snap s = SnapToRoads(g, waypoints[i]);
    if (s.distance > options.snap_distance) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%.1f", s.distance);
      throw std::invalid_argument(
          "StreetRoute: waypoint " + std::to_string(i) + " " + Point(waypoints[i]) + " is " + buf +
          " m from the nearest road (snap_distance = " + std::to_string(options.snap_distance) +
          " m)");
    }
    snaps.push_back(s);
  }
  std::vector<int> wp_node;
  std::vector<std::vector<std::pair<double, int>>> on_segment(g.segments.size());
  for (const Snap& s : snaps) {
    wp_node.push_back(g.AddNode(s.point));
    on_segment[s.segment].push_back({s.t, wp_node.back()});
  }
  for (size_t s = 0; s < g.segments.size(); ++s) {
    const auto& seg = g.segments[s];
    const Road& road = world.roads[seg.road];
    const bool both = !(options.respect_oneway && road.oneway);
    auto chain = on_segment[s];
    std::sort(chain.begin(), chain.end());
    int prev = seg.u;
    for (const auto& [t, node] : chain) {
      g.AddEdge(prev, node, seg.road, both);
      prev = node;
    }
    g.AddEdge(prev, seg.v, seg.road, both);
  }

  // The legs.
  std::vector<Vec> pts;
  std::vector<int> seg_road;
  for (size_t i = 0; i + 1 < wp_node.size(); ++i) {
    const auto [nodes, roads] = ShortestPath(g, wp_node[i], wp_node[i + 1]);
    if (nodes.empty()) {
      throw std::invalid_argument("StreetRoute: no street path from waypoint " + std::to_string(i) +
                                  " " + Point(waypoints[i]) + " to waypoint " +
                                  std::to_string(i + 1) + " " + Point(waypoints[i + 1]));
    }
    for (size_t k = 0; k < nodes.size(); ++k) {
      const Vec& p = g.node[nodes[k]];
      if (!pts.empty() && (p - pts.back()).norm() < 1e-6) continue;
      if (!pts.empty()) seg_road.push_back(roads[k - 1]);
      pts.push_back(p);
    }
  }
  if (pts.size() < 2) return pts;  // all waypoints at one point

  // Collinear vertices go (a straight street with vertices at every junction is one
  // segment); a change of offset between roads stays.
  std::vector<double> off;
  for (int r : seg_road) {
    off.push_back(std::isnan(options.lateral_offset) ? AutoOffset(world.roads[r])
                                                     : options.lateral_offset);
  }
  std::vector<Vec> simple{pts[0]};
  std::vector<double> simple_off;
  for (size_t k = 1; k < pts.size(); ++k) {
    if (k + 1 < pts.size()) {
      const Vec d0 = (pts[k] - simple.back()).normalized(), d1 = (pts[k + 1] - pts[k]).normalized();
      if (std::abs(Cross(d0, d1)) < 1e-4 && d0.dot(d1) > 0.0 && off[k - 1] == off[k]) continue;
    }
    simple.push_back(pts[k]);
    simple_off.push_back(off[k - 1]);
  }
  return RoundAndSample(OffsetPath(simple, simple_off, options), options);
}

std::vector<Eigen::Vector2d> DefaultCityRoute(const WorldDescription& city, double target_length) {
  if (!(target_length > 0.0)) {
    throw std::invalid_argument("DefaultCityRoute: " + base::Violation("target_length",
                                                                       target_length,
                                                                       "target_length > 0"));
  }
  const RouteOptions options;
  Graph g = BuildNodes(city, options.join_tolerance);
  for (const auto& s : g.segments) g.AddEdge(s.u, s.v, s.road, true);
  // Junctions: where three or more segments meet, or two at a turn.
  std::vector<int> junctions;
  for (size_t v = 0; v < g.node.size(); ++v) {
    if (g.adj[v].size() >= 3) {
      junctions.push_back(static_cast<int>(v));
    } else if (g.adj[v].size() == 2) {
      const Vec a = (g.node[g.adj[v][0].to] - g.node[v]).normalized();
      const Vec b = (g.node[g.adj[v][1].to] - g.node[v]).normalized();
      if (a.dot(b) > -0.7) junctions.push_back(static_cast<int>(v));
    }
  }
  auto nearest = [&](const Vec& p, double tol) {
    int best = -1;
    double bd = tol;
    for (int j : junctions) {
      const double d = (g.node[j] - p).norm();
      if (d < bd) best = j, bd = d;
    }
    return best;
  };
  // Shortest path lengths between junctions, to accept only straight circuit sides.
  std::map<int, std::vector<double>> dist;
  auto path_length = [&](int a, int b) {
    auto it = dist.find(a);
    if (it == dist.end()) {
      std::vector<double> d(g.node.size(), std::numeric_limits<double>::infinity());
      using Item = std::pair<double, int>;
      std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
      d[a] = 0.0;
      q.push({0.0, a});
      while (!q.empty()) {
        const auto [du, u] = q.top();
        q.pop();
        if (du > d[u]) continue;
        for (const auto& e : g.adj[u]) {
          if (du + e.length < d[e.to]) d[e.to] = du + e.length, q.push({d[e.to], e.to});
        }
      }
      it = dist.emplace(a, std::move(d)).first;
    }
    return it->second[b];
  };
  double best_err = std::numeric_limits<double>::infinity();
  std::array<int, 4> best{-1, -1, -1, -1};
  for (int a : junctions) {
    for (int c : junctions) {
      const Vec pa = g.node[a], pc = g.node[c];
      if (pc.x() < pa.x() + 40.0 || pc.y() < pa.y() + 40.0) continue;
      // a south-west, b south-east, c north-east, d north-west.
      const int b = nearest(Vec(pc.x(), pa.y()), 8.0), d = nearest(Vec(pa.x(), pc.y()), 8.0);
      if (b < 0 || d < 0) continue;
      const std::array<int, 4> k{a, d, c, b};  // clockwise
      double total = 0.0;
      bool straight = true;
      for (int s = 0; s < 4; ++s) {
        const double l = path_length(k[s], k[(s + 1) % 4]);
        const double e = (g.node[k[s]] - g.node[k[(s + 1) % 4]]).norm();
        straight = straight && l <= 1.02 * e;
        total += l;
      }
      if (!straight) continue;
      total += path_length(a, d);  // the first street again
      const double err = std::abs(total - target_length);
      if (err < best_err) best_err = err, best = k;
    }
  }
  if (best[0] < 0) {
    throw std::invalid_argument(
        "DefaultCityRoute: the world has no rectangular circuit of straight streets");
  }
  const std::vector<Vec> waypoints{g.node[best[0]], g.node[best[1]], g.node[best[2]],
                                   g.node[best[3]], g.node[best[0]], g.node[best[1]]};
  return StreetRoute(city, waypoints, options);
}

}  // namespace navgraph::sim
