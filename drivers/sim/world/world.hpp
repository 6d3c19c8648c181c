#pragma once

// The simulated world, in two layers (docs/simulator.md):
//
//  1. WorldDescription — the map: building footprints with heights, roads with lanes and
//     sidewalks, surface areas (grass, gravel, plazas), crossings and props, in a local
//     metric frame (x east, y north, z up, metres; the ground at z = 0). The procedural
//     city (procedural_city.hpp) and OpenStreetMap (osm/osm_world.hpp) both produce one.
//  2. WorldMesh — what the sensors see: triangles labelled with a ground-truth class
//     (msgs::PointLabel), an instance id and a material, built from a description by
//     BuildWorldMesh (mesh_builder.hpp). Ray casting (raycast.hpp) runs on it.
//
// Instance ids are unique in a world: 0 = none; buildings, roads, areas and props carry
// the ids the description gives them (< kDynamicInstanceBase); pedestrians and moving
// cars get kDynamicInstanceBase + their index in the crowd.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace navgraph::sim {

inline constexpr uint32_t kDynamicInstanceBase = 0x40000000u;

// A simple polygon with optional holes. The outer ring is counter-clockwise, holes are
// clockwise; rings are not closed (the last vertex is not repeated).
struct Polygon {
  std::vector<Eigen::Vector2d> outer;
  std::vector<std::vector<Eigen::Vector2d>> holes;
};

struct Building {
  uint32_t id = 0;         // instance id
  uint64_t source_id = 0;  // OSM way/relation id (relations negated), 0 if procedural
  Polygon footprint;
  double height = 10.0;           // [m] above the ground
  bool height_from_tags = false;  // height / building:levels given (else seeded)
};

enum class RoadKind : uint8_t {
  kPrimary,  // motorway/trunk/primary
  kSecondary,
  kTertiary,
  kResidential,  // residential/unclassified/living_street
  kService,
  kPedestrian,  // pedestrian street / footway / path: no curbs, paved
};

struct Road {
  uint32_t id = 0;  // instance id
  uint64_t source_id = 0;
  RoadKind kind = RoadKind::kResidential;
  std::vector<Eigen::Vector2d> centerline;  // ≥ 2 points
  int lanes = 2;                            // total, both directions
  double lane_width = 3.0;                  // [m]
  double sidewalk_width = 2.0;              // [m] each side that has one; 0 = none
  bool sidewalk_left = true;                // left of the centerline's direction
  bool sidewalk_right = true;
  double kerb_height = 0.12;  // [m] sidewalk top above the road, 0.10–0.15
  bool oneway = false;

  double carriageway_width() const { return lanes * lane_width; }
};

enum class Surface : uint8_t {
  kAsphalt,  // road carriageway
  kPaving,   // sidewalk, plaza (concrete slabs)
  kGrass,
  kGravel,
  kPaint,  // road markings, crossings (retro-reflective)
};

// A ground area with its own surface (a park's lawn, a gravel path, a square). Areas lie
// on the ground (z = elevation); they do not carry curbs.
struct Area {
  uint32_t id = 0;
  Polygon polygon;
  Surface surface = Surface::kGrass;
  double elevation = 0.0;  // [m]
};

// A pedestrian crossing: a rectangle of paint across a road.
struct Crossing {
  uint32_t id = 0;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d along = Eigen::Vector2d::UnitX();  // unit vector across the road
  double length = 8.0;                               // [m] across the road
  double width = 3.0;                                // [m] along the road
};

enum class PropKind : uint8_t { kTree, kPole, kBollard, kBench, kParkedCar };

struct Prop {
  uint32_t id = 0;
  PropKind kind = PropKind::kTree;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double heading = 0.0;  // [rad], counter-clockwise from +x
  double base_z = 0.0;   // [m], the surface it stands on (sidewalk top, road)
  // Shape parameters by kind (metres): tree: height, trunk radius, crown radius;
  // pole: height, radius; bollard: height, radius; bench: length, depth, height;
  // parked car: length, width, height.
  std::array<double, 3> size{};
};

// The local frame's georeference, recorded in every output.
struct Georeference {
  double latitude = 0.0;    // [deg] WGS84 of the local origin
  double longitude = 0.0;   // [deg]
  std::string projection;   // PROJ string of the local metric frame
  std::string attribution;  // e.g. "© OpenStreetMap contributors"
};

struct WorldDescription {
  std::string name;
  Georeference georeference;
  Eigen::Vector2d min = Eigen::Vector2d::Zero();  // bounds of the world [m]
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
  std::vector<Building> buildings;
  std::vector<Road> roads;
  std::vector<Area> areas;
  std::vector<Crossing> crossings;
  std::vector<Prop> props;
};

// Surface materials of the mesh; reflectivity is a diffuse albedo at 905 nm.
enum class Material : uint8_t {
  kAsphalt,
  kPaving,
  kConcrete /*curbs*/,
  kGrass,
  kGravel,
  kPaint,
  kFacade,
  kGlass,
  kBark,
  kFoliage,
  kMetal,
  kWood,
  kCarPaint,
  kClothDark,
  kClothLight,
  kSkin,
  kCount
};

struct MaterialProperties {
  float reflectivity;  // diffuse albedo [0, 1]
  float retro;         // extra retro-reflection at normal incidence [0, 1]
  float dropout;       // probability of no return at normal incidence
};
const MaterialProperties& PropertiesOf(Material m);

// Triangles for the ray caster. Per triangle: class, instance, material.
struct WorldMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint16_t> label;  // msgs::PointLabel
  std::vector<uint32_t> instance;
  std::vector<Material> material;

  size_t size() const { return triangles.size(); }
  // Appends a triangle (vertices a, b, c counter-clockwise seen from its front).
  void AddTriangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                   uint16_t label, uint32_t instance, Material material);
  // Appends the triangles of another mesh.
  void Append(const WorldMesh& other);
};

}  // namespace navgraph::sim
