#include "mapping/eval/surface_distance.hpp"

#include <embree3/rtcore.h>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/violation.hpp"
#include "navgraph/msgs/messages.hpp"

namespace navgraph::mapping {
namespace {

[[noreturn]] void ThrowEmbree(RTCDevice device, const char* what) {
  const RTCError e = device ? rtcGetDeviceError(device) : RTC_ERROR_UNKNOWN;
  throw std::runtime_error(std::string("SurfaceDistance: Embree: ") + what + " failed (error " +
                           std::to_string(static_cast<int>(e)) + ")");
}

// Per query: the mesh and the best triangle so far (the radius is Embree's).
struct QueryState {
  const float* vertices;
  const uint32_t* triangles;
  uint32_t best = kNoTriangle;
  float best_distance = std::numeric_limits<float>::infinity();
};

bool ClosestPointCallback(RTCPointQueryFunctionArguments* args) {
  auto* s = static_cast<QueryState*>(args->userPtr);
  const uint32_t prim = args->primID;
  const uint32_t* t = s->triangles + 3 * static_cast<size_t>(prim);
  const auto vertex = [&](uint32_t i) {
    return Eigen::Vector3f(s->vertices[3 * i], s->vertices[3 * i + 1], s->vertices[3 * i + 2]);
  };
  const Eigen::Vector3f p(args->query->x, args->query->y, args->query->z);
  const Eigen::Vector3f c = ClosestPointOnTriangle(p, vertex(t[0]), vertex(t[1]), vertex(t[2]));
  const float d = (c - p).norm();
  if (d > args->query->radius) return false;
  // Ties (a point over a shared edge) go to the lower index, whatever the traversal order.
  if (d < s->best_distance || (d == s->best_distance && prim < s->best)) {
    s->best_distance = d;
    s->best = prim;
  }
  if (d < args->query->radius) {
    args->query->radius = d;  // shrinks the search: Embree prunes farther nodes
    return true;
  }
  return false;
}

}  // namespace

Eigen::Vector3f ClosestPointOnTriangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                       const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5: the Voronoi region of p among the
  // vertices, edges and face, by barycentric tests.
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.f && d2 <= 0.f) return a;
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.f && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.f && d1 >= 0.f && d3 <= 0.f) {
    const float den = d1 - d3;
    return den > 0.f ? Eigen::Vector3f(a + (d1 / den) * ab) : a;
  }
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.f && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.f && d2 >= 0.f && d6 <= 0.f) {
    const float den = d2 - d6;
    return den > 0.f ? Eigen::Vector3f(a + (d2 / den) * ac) : a;
  }
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.f && (d4 - d3) >= 0.f && (d5 - d6) >= 0.f) {
    const float den = (d4 - d3) + (d5 - d6);
    return den > 0.f ? Eigen::Vector3f(b + ((d4 - d3) / den) * (c - b)) : b;
  }
  const float sum = va + vb + vc;
  if (!(sum > 0.f)) {
    // Degenerate (zero-area) triangle not caught above: the nearest of its three edges.
    Eigen::Vector3f best = a;
    float best_d = (p - a).squaredNorm();
    const Eigen::Vector3f ends[3][2] = {{a, b}, {b, c}, {c, a}};
    for (const auto& e : ends) {
      const Eigen::Vector3f d = e[1] - e[0];
      const float l2 = d.squaredNorm();
      const float s = l2 > 0.f ? std::clamp((p - e[0]).dot(d) / l2, 0.f, 1.f) : 0.f;
      const Eigen::Vector3f q = e[0] + s * d;
      if ((p - q).squaredNorm() < best_d) {
        best_d = (p - q).squaredNorm();
        best = q;
      }
    }
    return best;
  }
  const float v = vb / sum, w = vc / sum;
  return a + v * ab + w * ac;
}

struct SurfaceDistance::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  const float* vertices = nullptr;
  const uint32_t* triangles = nullptr;
  size_t count = 0;
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

SurfaceDistance::SurfaceDistance(std::span<const Eigen::Vector3f> vertices,
                                 std::span<const std::array<uint32_t, 3>> triangles)
    : impl_(std::make_unique<Impl>()) {
  for (size_t i = 0; i < triangles.size(); ++i)
    for (uint32_t v : triangles[i])
      if (v >= vertices.size())
        throw std::invalid_argument("SurfaceDistance: triangle " + std::to_string(i) +
                                    " has vertex " + std::to_string(v) + " of only " +
                                    std::to_string(vertices.size()));
  Impl& m = *impl_;
  m.device = rtcNewDevice(nullptr);
  if (m.device == nullptr) ThrowEmbree(nullptr, "rtcNewDevice");
  m.scene = rtcNewScene(m.device);
  if (m.scene == nullptr) ThrowEmbree(m.device, "rtcNewScene");
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_HIGH);
  m.count = triangles.size();
  if (!triangles.empty()) {
    RTCGeometry g = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertices.size()));
    auto* t = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), triangles.size()));
    if (v == nullptr || t == nullptr) ThrowEmbree(m.device, "rtcSetNewGeometryBuffer");
    for (size_t i = 0; i < vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + k] = vertices[i][k];
    for (size_t i = 0; i < triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) t[3 * i + k] = triangles[i][k];
    m.vertices = v;  // the buffers live as long as the scene holds the geometry
    m.triangles = t;
    rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_HIGH);
    rtcCommitGeometry(g);
    rtcAttachGeometry(m.scene, g);
    rtcReleaseGeometry(g);
  }
  rtcCommitScene(m.scene);
  if (rtcGetDeviceError(m.device) != RTC_ERROR_NONE) ThrowEmbree(m.device, "the BVH build");
}

SurfaceDistance::~SurfaceDistance() = default;

size_t SurfaceDistance::triangles() const { return impl_->count; }

ClosestTriangle SurfaceDistance::Query(const Eigen::Vector3f& p, float max_distance) const {
  ClosestTriangle out;
  const Impl& m = *impl_;
  if (m.count == 0 || !p.allFinite() || !(max_distance >= 0.f)) return out;
  RTCPointQuery q;
  q.x = p.x();
  q.y = p.y();
  q.z = p.z();
  q.time = 0.f;
  q.radius = max_distance;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  QueryState state{m.vertices, m.triangles};
  rtcPointQuery(m.scene, &q, &context, ClosestPointCallback, &state);
  if (state.best != kNoTriangle && state.best_distance <= max_distance) {
    out.distance = state.best_distance;
    out.triangle = state.best;
  }
  return out;
}

void SurfaceDistance::Query(std::span<const Eigen::Vector3f> points, float max_distance,
                            std::span<ClosestTriangle> out) const {
  if (out.size() != points.size())
    throw std::invalid_argument("SurfaceDistance::Query: " + std::to_string(out.size()) +
                                " results for " + std::to_string(points.size()) + " points");
  tbb::parallel_for(tbb::blocked_range<size_t>(0, points.size(), 4096),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i != r.end(); ++i)
                        out[i] = Query(points[i], max_distance);
                    });
}

std::string Validate(const SurfaceEvalConfig& c) {
  std::ostringstream out;
  if (!(c.off_surface_distance > 0.f && std::isfinite(c.off_surface_distance)))
    base::AddViolation(out, "off_surface_distance", c.off_surface_distance,
                       "0 < off_surface_distance");
  for (size_t i = 0; i < c.within.size(); ++i)
    if (!(c.within[i] >= 0.f && c.within[i] <= c.off_surface_distance))
      base::AddViolation(out, "within[" + std::to_string(i) + "]", c.within[i],
                         "0 <= within <= off_surface_distance");
  return out.str();
}

std::string LabelName(uint16_t label) {
  using L = msgs::PointLabel;
  switch (static_cast<L>(label)) {
    case L::kUnknown:
      return "unknown";
    case L::kGround:
      return "ground";
    case L::kObstacle:
      return "obstacle";
    case L::kBuilding:
      return "building";
    case L::kVegetation:
      return "vegetation";
    case L::kPole:
      return "pole";
    case L::kVehicle:
      return "vehicle";
    case L::kPedestrian:
      return "pedestrian";
    case L::kCurb:
      return "curb";
    case L::kRoad:
      return "road";
    case L::kSidewalk:
      return "sidewalk";
    case L::kGrass:
      return "grass";
    case L::kGravel:
      return "gravel";
    case L::kCrossing:
      return "crossing";
    case L::kBollard:
      return "bollard";
    case L::kBench:
      return "bench";
    case L::kTrunk:
      return "trunk";
  }
  return "label_" + std::to_string(label);
}

SurfaceEvalResult SummariseSurfaceDistances(std::span<const ClosestTriangle> closest,
                                            std::span<const uint16_t> triangle_labels,
                                            size_t non_finite, const SurfaceEvalConfig& config) {
  SurfaceEvalResult r;
  r.points = closest.size();
  r.non_finite = std::min(non_finite, closest.size());
  std::vector<double> d;
  d.reserve(closest.size());
  std::map<uint16_t, std::vector<double>> by_class;
  for (const ClosestTriangle& c : closest) {
    if (c.triangle == kNoTriangle || !(c.distance <= config.off_surface_distance)) continue;
    d.push_back(c.distance);
    if (c.triangle < triangle_labels.size())
      by_class[triangle_labels[c.triangle]].push_back(c.distance);
  }
  const size_t finite = r.points - r.non_finite;
  r.on_surface = d.size();
  r.off_surface = finite - r.on_surface;
  r.off_surface_share =
      finite ? static_cast<double>(r.off_surface) / static_cast<double>(finite) : 0.0;
  for (float w : config.within) {
    ShareWithin s;
    s.distance = w;
    const size_t n = static_cast<size_t>(
        std::count_if(d.begin(), d.end(), [w](double v) { return v <= static_cast<double>(w); }));
    s.of_on_surface = d.empty() ? 0.0 : static_cast<double>(n) / static_cast<double>(d.size());
    s.of_all = finite ? static_cast<double>(n) / static_cast<double>(finite) : 0.0;
    r.within.push_back(s);
  }
  r.distance = ComputeStats(std::move(d));
  for (auto& [label, v] : by_class) {
    ClassSurfaceStats c;
    c.label = label;
    c.name = LabelName(label);
    c.distance = ComputeStats(std::move(v));
    r.per_class.push_back(std::move(c));
  }
  return r;
}

}  // namespace navgraph::mapping
