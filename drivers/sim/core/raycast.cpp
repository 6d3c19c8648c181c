#include "sim/core/raycast.hpp"

#include <embree3/rtcore.h>

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace navgraph::sim {
namespace {

[[noreturn]] void ThrowEmbree(RTCDevice device, const char* what) {
  const RTCError e = rtcGetDeviceError(device);
  throw std::runtime_error(std::string("Embree: ") + what + " failed (error " +
                           std::to_string(static_cast<int>(e)) + ")");
}

// A committed scene of one triangle mesh; the buffers are Embree's (shared layout).
RTCScene BuildTriangleScene(RTCDevice device, const WorldMesh& mesh, RTCBuildQuality quality) {
  RTCScene scene = rtcNewScene(device);
  if (scene == nullptr) ThrowEmbree(device, "rtcNewScene");
  rtcSetSceneBuildQuality(scene, quality);
  if (!mesh.triangles.empty()) {
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                          mesh.vertices.size()));
    auto* t = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0,
                                                             RTC_FORMAT_UINT3, 3 * sizeof(uint32_t),
                                                             mesh.triangles.size()));
    if (v == nullptr || t == nullptr) ThrowEmbree(device, "rtcSetNewGeometryBuffer");
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
      v[3 * i] = mesh.vertices[i].x();
      v[3 * i + 1] = mesh.vertices[i].y();
      v[3 * i + 2] = mesh.vertices[i].z();
    }
    for (size_t i = 0; i < mesh.triangles.size(); ++i) {
      t[3 * i] = mesh.triangles[i][0];
      t[3 * i + 1] = mesh.triangles[i][1];
      t[3 * i + 2] = mesh.triangles[i][2];
    }
    rtcSetGeometryBuildQuality(geometry, quality);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(scene);
  if (rtcGetDeviceError(device) != RTC_ERROR_NONE) ThrowEmbree(device, "the BVH build");
  return scene;
}

// The unit shapes of crowd.hpp: box [-0.5, 0.5]^3, cylinder r 0.5 along z in
// [-0.5, 0.5] (12 sides), sphere r 0.5 (an icosahedron subdivided once, 80 faces).
WorldMesh UnitShape(Shape shape) {
  WorldMesh mesh;
  using V = Eigen::Vector3f;
  auto tri = [&mesh](const V& a, const V& b, const V& c) {
    mesh.AddTriangle(a, b, c, 0, 0, Material::kClothDark);
  };
  auto quad = [&tri](const V& a, const V& b, const V& c, const V& d) {
    tri(a, b, c);
    tri(a, c, d);
  };
  switch (shape) {
    case Shape::kBox: {
      const float h = 0.5f;
      const V p[8] = {{-h, -h, -h}, {h, -h, -h}, {h, h, -h}, {-h, h, -h},
                      {-h, -h, h},  {h, -h, h},  {h, h, h},  {-h, h, h}};
      quad(p[0], p[3], p[2], p[1]);  // bottom
      quad(p[4], p[5], p[6], p[7]);  // top
      quad(p[0], p[1], p[5], p[4]);
      quad(p[1], p[2], p[6], p[5]);
      quad(p[2], p[3], p[7], p[6]);
      quad(p[3], p[0], p[4], p[7]);
      break;
    }
    case Shape::kCylinder: {
      constexpr int kSides = 12;
      for (int i = 0; i < kSides; ++i) {
        const float a0 = 2.f * static_cast<float>(M_PI) * i / kSides;
        const float a1 = 2.f * static_cast<float>(M_PI) * (i + 1) / kSides;
        const V b0(0.5f * std::cos(a0), 0.5f * std::sin(a0), -0.5f);
        const V b1(0.5f * std::cos(a1), 0.5f * std::sin(a1), -0.5f);
        const V t0(b0.x(), b0.y(), 0.5f), t1(b1.x(), b1.y(), 0.5f);
        quad(b0, b1, t1, t0);
        tri(V(0, 0, 0.5f), t0, t1);
        tri(V(0, 0, -0.5f), b1, b0);
      }
      break;
    }
    case Shape::kSphere: {
      const float g = (1.f + std::sqrt(5.f)) / 2.f;
      std::vector<V> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                          {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                          {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
      const int f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
      auto on = [](const V& p) { return V(0.5f * p.normalized()); };
      for (const auto& t : f) {
        const V a = on(v[t[0]]), b = on(v[t[1]]), c = on(v[t[2]]);
        const V ab = on(a + b), bc = on(b + c), ca = on(c + a);
        tri(a, ab, ca);
        tri(b, bc, ab);
        tri(c, ca, bc);
        tri(ab, bc, ca);
      }
      break;
    }
  }
  return mesh;
}

void InitRay(RTCRayHit& rh, const Eigen::Vector3f& o, const Eigen::Vector3f& d, float tfar) {
  rh.ray.org_x = o.x();
  rh.ray.org_y = o.y();
  rh.ray.org_z = o.z();
  rh.ray.dir_x = d.x();
  rh.ray.dir_y = d.y();
  rh.ray.dir_z = d.z();
  rh.ray.tnear = 0.f;
  rh.ray.tfar = tfar;
  rh.ray.time = 0.f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

}  // namespace

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene world = nullptr;
  RTCScene shapes[3] = {nullptr, nullptr, nullptr};
  RTCScene dynamic = nullptr;
  std::vector<uint16_t> label;
  std::vector<uint32_t> instance;
  std::vector<Material> material;
  // Per dynamic geometry id: its part and the inverse-transpose of its linear part (to
  // bring the object-space normal into the world).
  std::vector<BodyPart> parts;
  std::vector<Eigen::Matrix3f> normal_matrix;
  std::vector<RTCGeometry> pool;  // instance geometries, geometry id = index
  std::vector<Shape> pool_shape;
  size_t active = 0;

  ~Impl() {
    for (RTCGeometry g : pool) rtcReleaseGeometry(g);
    if (dynamic != nullptr) rtcReleaseScene(dynamic);
    for (RTCScene s : shapes)
      if (s != nullptr) rtcReleaseScene(s);
    if (world != nullptr) rtcReleaseScene(world);
    if (device != nullptr) rtcReleaseDevice(device);
  }
};

RayCaster::RayCaster(const WorldMesh& mesh) : impl_(std::make_unique<Impl>()) {
  // One build thread: the BVH (and so the hit chosen between coincident triangles) is
  // the same every run.
  impl_->device = rtcNewDevice("threads=1");
  if (impl_->device == nullptr) throw std::runtime_error("Embree: rtcNewDevice failed");
  impl_->world = BuildTriangleScene(impl_->device, mesh, RTC_BUILD_QUALITY_HIGH);
  impl_->label = mesh.label;
  impl_->instance = mesh.instance;
  impl_->material = mesh.material;
  for (Shape s : {Shape::kBox, Shape::kCylinder, Shape::kSphere})
    impl_->shapes[static_cast<int>(s)] =
        BuildTriangleScene(impl_->device, UnitShape(s), RTC_BUILD_QUALITY_HIGH);
  impl_->dynamic = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->dynamic, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(impl_->dynamic, RTC_BUILD_QUALITY_LOW);
  rtcCommitScene(impl_->dynamic);
}

RayCaster::~RayCaster() = default;

size_t RayCaster::static_triangles() const { return impl_->label.size(); }
size_t RayCaster::dynamic_parts() const { return impl_->active; }

void RayCaster::SetDynamic(std::span<const BodyPart> parts) {
  Impl& m = *impl_;
  m.parts.clear();
  m.normal_matrix.clear();
  size_t n = 0;
  for (const BodyPart& part : parts) {
    const Eigen::Matrix3f linear = part.transform.leftCols<3>();
    const float det = linear.determinant();
    if (!std::isfinite(det) || std::abs(det) < 1e-12f) continue;
    if (n == m.pool.size()) {
      RTCGeometry g = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(g, m.shapes[static_cast<int>(part.shape)]);
      rtcAttachGeometryByID(m.dynamic, g, static_cast<unsigned>(n));
      m.pool.push_back(g);
      m.pool_shape.push_back(part.shape);
    } else if (m.pool_shape[n] != part.shape) {
      rtcSetGeometryInstancedScene(m.pool[n], m.shapes[static_cast<int>(part.shape)]);
      m.pool_shape[n] = part.shape;
    }
    if (n >= m.active) rtcEnableGeometry(m.pool[n]);
    rtcSetGeometryTransform(m.pool[n], 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, part.transform.data());
    rtcCommitGeometry(m.pool[n]);
    m.parts.push_back(part);
    m.normal_matrix.push_back(linear.inverse().transpose());
    ++n;
  }
  for (size_t i = n; i < m.active; ++i) rtcDisableGeometry(m.pool[i]);
  m.active = n;
  rtcCommitScene(m.dynamic);
}

Hit RayCaster::Cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                    float max_range) const {
  const Impl& m = *impl_;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  InitRay(rh, origin, direction, max_range);
  rtcIntersect1(m.world, &context, &rh);
  Hit hit;
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
  if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
    hit.hit = true;
    hit.distance = rh.ray.tfar;
    hit.label = m.label[rh.hit.primID];
    hit.instance = m.instance[rh.hit.primID];
    hit.material = m.material[rh.hit.primID];
    normal = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
  }
  if (m.active > 0) {
    const float tfar = rh.ray.tfar;
    InitRay(rh, origin, direction, tfar);
    rtcIntersect1(m.dynamic, &context, &rh);
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
      const size_t i = rh.hit.instID[0];
      const BodyPart& part = m.parts[i];
      hit.hit = true;
      hit.distance = rh.ray.tfar;
      hit.label = part.label;
      hit.instance = part.instance;
      hit.material = part.material;
      normal = m.normal_matrix[i] * Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
    }
  }
  if (hit.hit) {
    const float len = normal.norm();
    normal = len > 0.f ? Eigen::Vector3f(normal / len) : Eigen::Vector3f(-direction);
    hit.normal = normal.dot(direction) > 0.f ? Eigen::Vector3f(-normal) : normal;
  }
  return hit;
}

void RayCaster::Cast(const Eigen::Vector3f& origin, std::span<const Eigen::Vector3f> directions,
                     float max_range, std::span<Hit> out) const {
  if (out.size() < directions.size())
    throw std::invalid_argument("RayCaster::Cast: fewer results than directions");
  for (size_t i = 0; i < directions.size(); ++i) out[i] = Cast(origin, directions[i], max_range);
}

}  // namespace navgraph::sim
