#include "sim/core/raycast.hpp"

#include <embree3/rtcore.h>
#include <oneapi/tbb/task_arena.h>

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/mesh/mesh_builder.hpp"

namespace navgraph::sim {
namespace {

[[noreturn]] void ThrowEmbree(RTCDevice device, const char* what) {
  const RTCError e = rtcGetDeviceError(device);
  throw std::runtime_error(std::string("Embree: ") + what + " failed (error " +
                           std::to_string(static_cast<int>(e)) + ")");
}

// Commits a scene on one thread (a one-slot TBB arena: Embree's builder spawns its tasks
// into the caller's arena), so that the BVH does not depend on the thread count.
void Commit(RTCScene scene) {
  static tbb::task_arena arena(1);
  arena.execute([scene] { rtcCommitScene(scene); });
}

// A committed scene of one triangle mesh; the buffers are Embree's (shared layout).
RTCScene BuildTriangleScene(RTCDevice device, const WorldMesh& mesh, RTCBuildQuality quality) {
  RTCScene scene = rtcNewScene(device);
  if (scene == nullptr) ThrowEmbree(device, "rtcNewScene");
  rtcSetSceneBuildQuality(scene, quality);
  // Not RTC_SCENE_FLAG_ROBUST: it costs 40% of the LIDAR's speed (measured with
  // sim_bench). The fast test lets a ray through an exact shared edge of two triangles
  // (≈0.5% of rays cast down on a grid aligned with the ground cells, none on a grid
  // off it); Cast re-casts the rays going down that missed (sim_lidar_test).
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
  Commit(scene);
  if (rtcGetDeviceError(device) != RTC_ERROR_NONE) ThrowEmbree(device, "the BVH build");
  return scene;
}

// The unit shapes of crowd.hpp (sim/mesh builds them as it builds the props).
WorldMesh UnitShape(Shape shape) {
  WorldMesh mesh;
  const ShapeTransform identity = ShapeTransform::Identity();
  switch (shape) {
    case Shape::kBox:
      AddBox(mesh, identity, 0, 0, Material::kClothDark);
      break;
    case Shape::kCylinder:
      AddCylinder(mesh, identity, 0, 0, Material::kClothDark, 12);
      break;
    case Shape::kSphere:
      AddSphere(mesh, identity, 0, 0, Material::kClothDark, 1);
      break;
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
  // Not "threads=1": Embree caps the whole process's TBB parallelism with it, which
  // starves the engine's flow graph when the simulator runs inside it (drivers.sim).
  // The builds run in a one-thread arena instead (Commit), so the BVH — and the hit
  // chosen between coincident triangles — is the same every run.
  impl_->device = rtcNewDevice(nullptr);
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
  Commit(impl_->dynamic);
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
  Commit(m.dynamic);
}

Hit RayCaster::Cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction,
                    float max_range) const {
  Hit hit;
  Cast(std::span<const Eigen::Vector3f>(&origin, 1),
       std::span<const Eigen::Vector3f>(&direction, 1), max_range, std::span<Hit>(&hit, 1));
  return hit;
}

void RayCaster::Cast(std::span<const Eigen::Vector3f> origins,
                     std::span<const Eigen::Vector3f> directions, float max_range,
                     std::span<Hit> out) const {
  if (origins.size() != directions.size() || out.size() < directions.size())
    throw std::invalid_argument("RayCaster::Cast: origins, directions and results differ in size");
  const Impl& m = *impl_;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (size_t base = 0; base < directions.size(); base += 16) {
    const size_t n = std::min<size_t>(16, directions.size() - base);
    for (size_t k = 0; k < 16; ++k) {
      const size_t i = base + std::min(k, n - 1);
      valid[k] = k < n ? -1 : 0;
      rh.ray.org_x[k] = origins[i].x();
      rh.ray.org_y[k] = origins[i].y();
      rh.ray.org_z[k] = origins[i].z();
      rh.ray.dir_x[k] = directions[i].x();
      rh.ray.dir_y[k] = directions[i].y();
      rh.ray.dir_z[k] = directions[i].z();
      rh.ray.tnear[k] = 0.f;
      rh.ray.tfar[k] = max_range;
      rh.ray.time[k] = 0.f;
      rh.ray.mask[k] = 0xFFFFFFFFu;
      rh.ray.id[k] = static_cast<unsigned>(k);
      rh.ray.flags[k] = 0;
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, m.world, &context, &rh);
    // A ray going down must meet the ground; one that slipped through a shared edge of
    // two ground cells (Embree's fast, non-watertight test) is cast again 0.1 mm aside.
    for (size_t k = 0; k < n; ++k) {
      if (rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID || !(rh.ray.dir_z[k] < 0.f)) continue;
      RTCRayHit one;
      const Eigen::Vector3f o = origins[base + k] + Eigen::Vector3f(1e-4f, 0.7e-4f, 0.f);
      InitRay(one, o, directions[base + k], max_range);
      rtcIntersect1(m.world, &context, &one);
      if (one.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      rh.ray.tfar[k] = one.ray.tfar;
      rh.hit.geomID[k] = one.hit.geomID;
      rh.hit.primID[k] = one.hit.primID;
      rh.hit.Ng_x[k] = one.hit.Ng_x;
      rh.hit.Ng_y[k] = one.hit.Ng_y;
      rh.hit.Ng_z[k] = one.hit.Ng_z;
    }
    std::array<Eigen::Vector3f, 16> normal;
    for (size_t k = 0; k < n; ++k) {
      Hit& hit = out[base + k];
      hit = Hit{};
      if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
      const unsigned prim = rh.hit.primID[k];
      hit.hit = true;
      hit.distance = rh.ray.tfar[k];
      hit.label = m.label[prim];
      hit.instance = m.instance[prim];
      hit.material = m.material[prim];
      normal[k] = {rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]};
    }
    if (m.active > 0) {
      // The moving parts, up to the static hit.
      for (size_t k = 0; k < 16; ++k) {
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, m.dynamic, &context, &rh);
      for (size_t k = 0; k < n; ++k) {
        if (rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
        const size_t i = rh.hit.instID[0][k];
        const BodyPart& part = m.parts[i];
        Hit& hit = out[base + k];
        hit.hit = true;
        hit.distance = rh.ray.tfar[k];
        hit.label = part.label;
        hit.instance = part.instance;
        hit.material = part.material;
        normal[k] =
            m.normal_matrix[i] * Eigen::Vector3f(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]);
      }
    }
    for (size_t k = 0; k < n; ++k) {
      Hit& hit = out[base + k];
      if (!hit.hit) continue;
      const Eigen::Vector3f& d = directions[base + k];
      const float len = normal[k].norm();
      Eigen::Vector3f nk = len > 0.f ? Eigen::Vector3f(normal[k] / len) : Eigen::Vector3f(-d);
      hit.normal = nk.dot(d) > 0.f ? Eigen::Vector3f(-nk) : nk;
    }
  }
}

}  // namespace navgraph::sim
