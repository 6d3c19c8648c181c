#pragma once

// Ray casting against the simulated world with Embree (docs/simulator.md, "Sensors").
// The static world (buildings, ground, props) is one triangle BVH built once; the
// moving actors (pedestrians' body parts, cars) are instances of three unit shapes in
// a small second scene rebuilt whenever they move (SetDynamic). A ray is cast into both
// and the nearer hit kept.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>

#include "sim/crowd/crowd.hpp"
#include "sim/world/world.hpp"

namespace navgraph::sim {

struct Hit {
  bool hit = false;
  float distance = 0.f;                               // [m] along the unit direction
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();  // unit, facing the ray
  uint16_t label = 0;                                 // msgs::PointLabel
  uint32_t instance = 0;
  Material material = Material::kAsphalt;
};

class RayCaster {
 public:
  // Builds the static BVH of `world` (copied into Embree's buffers). Throws
  // std::runtime_error with Embree's error if the device or the build fails.
  explicit RayCaster(const WorldMesh& world);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // Replaces the moving parts. Parts with a singular transform are skipped.
  void SetDynamic(std::span<const BodyPart> parts);

  // Casts rays from `origins[i]` along the unit `directions[i]` up to `max_range` [m];
  // one result per ray. Rays go to Embree in packets of 16 (one HDL-32E firing is two),
  // which traverses coherent rays together. Thread-compatible (const, but not with
  // SetDynamic).
  void Cast(std::span<const Eigen::Vector3f> origins, std::span<const Eigen::Vector3f> directions,
            float max_range, std::span<Hit> out) const;
  Hit Cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& direction, float max_range) const;

  size_t static_triangles() const;
  size_t dynamic_parts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navgraph::sim
