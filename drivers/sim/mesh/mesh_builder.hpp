#pragma once

// The world mesh the LIDAR is ray-cast against (docs/simulator.md, "Mesh"), built from a
// WorldDescription. It carries what the paper's obstacle grid must find (Sec. 4.2): walls
// ("obstacles with large height change"), kerbs of 0.10–0.15 m ("obstacles with little
// height change") and road surfaces of different materials (asphalt, paving, grass,
// gravel, paint) for the intensity cue.
//
// The ground is rasterised, not built from polygons: every cell of a grid (ground_cell)
// gets one class by priority — building > carriageway (crossing paint on it) > sidewalk
// band > pedestrian way > area > plain ground — then runs of cells of the same surface are
// merged greedily into rectangles, and a vertical face is put on every cell edge where
// the two sides differ in height (the kerbs), merged into long runs. One layer of cells
// cannot overlap itself, so overlapping or duplicate OSM ways, self-touching polygons and
// junctions of any shape give a ground without holes and without z-fighting; the price
// is that a kerb not parallel to a grid axis is a staircase of one cell (its error is at
// most half a cell). The grid is worked in square tiles, so memory does not grow with the
// world (a 1 km × 1 km world at 0.2 m is 25 M cells, never held at once).
//
// Thread-compatible: BuildWorldMesh and the shape helpers only touch their arguments.

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "sim/world/world.hpp"

namespace navgraph::sim {

struct MeshConfig {
  // Ground raster.
  double ground_cell = 0.2;  // [m] cell edge of the ground grid; kerbs are exact to ±cell/2
  int tile_cells = 256;      // [cells] edge of a square work tile (memory bound, ≥ 16)
  Material ground_material = Material::kPaving;  // plain ground (kGround) outside all else
  double max_ground_cells = 2e9;                 // refuse worlds whose grid exceeds this many cells

  // Pedestrian crossings (zebra): paint stripes parallel to the road, alternating with
  // asphalt across it, starting with paint at one end of the crossing.
  double stripe_width = 0.5;  // [m] width of a painted stripe
  double stripe_gap = 0.5;    // [m] asphalt between stripes
  // Dropped kerbs: within a crossing's width the sidewalk is flush with the road (z = 0,
  // still kSidewalk) out to the crossing's ends + the nearest road's sidewalk width, so
  // there is no kerb in the walking direction; its sides are kerbs of the full height.
  bool dropped_kerbs = true;

  // Building facades: per floor a band of windows (kGlass) between piers (kFacade).
  double floor_height = 3.0;   // [m]
  double window_bottom = 1.0;  // [m] above the floor
  double window_top = 2.4;     // [m] above the floor (≤ floor_height)
  double window_width = 1.5;   // [m]
  double pier_width = 1.0;     // [m] facade between windows and at the wall's ends
  // Flat roofs at the building height (kBuilding, kConcrete), from the ground raster (so
  // stepped like a diagonal kerb); a floor at z = 0 (kGround) lies under every building.
  bool roofs = true;

  // Props and unit shapes.
  int cylinder_sides = 10;      // sides of trunks, poles, bollards, wheels (≥ 3)
  int sphere_subdivisions = 1;  // icosphere subdivisions of tree crowns (0–3: 20·4^n faces)
};

// "" if the config is usable, else the first violated constraint, e.g.
// "ground_cell = -1. Violated constraint: 0 < ground_cell <= 2".
std::string Validate(const MeshConfig& config);

// The world's mesh: the ground over [min, max] (every vertical ray inside the bounds hits
// it), building walls with windows (and roofs), and the props. Instance ids are the
// description's ids (building.id, road.id for carriageways, sidewalks and kerbs, area.id,
// crossing.id, prop.id; plain ground 0). Throws std::invalid_argument naming the field if
// the config is invalid or the description has empty/non-finite bounds or non-finite
// coordinates.
WorldMesh BuildWorldMesh(const WorldDescription& world, const MeshConfig& config = {});

// Unit shapes, mapped to the world by x_world = transform · [x_unit; 1] (rotation × scale
// and translation; a mirroring transform keeps the faces outward). All closed and outward
// facing.
using ShapeTransform = Eigen::Matrix<float, 3, 4>;

// The transform of a unit shape scaled to `size` (x, y, z extents), turned by `heading`
// [rad] about z and centred at `center`.
ShapeTransform PlaceShape(const Eigen::Vector3f& center, float heading,
                          const Eigen::Vector3f& size);

// The box [-0.5, 0.5]^3 (12 triangles).
void AddBox(WorldMesh& mesh, const ShapeTransform& transform, uint16_t label, uint32_t instance,
            Material material);
// The cylinder of radius 0.5 along z from -0.5 to 0.5 with `sides` sides and both caps
// (4·sides triangles).
void AddCylinder(WorldMesh& mesh, const ShapeTransform& transform, uint16_t label,
                 uint32_t instance, Material material, int sides = 10);
// The sphere of radius 0.5 as an icosphere of 20·4^subdivisions triangles.
void AddSphere(WorldMesh& mesh, const ShapeTransform& transform, uint16_t label, uint32_t instance,
               Material material, int subdivisions = 1);

// One prop, as BuildWorldMesh makes it (instance = prop.id). Sizes ≤ 0 take typical ones.
//  tree: trunk cylinder (kTrunk, kBark) up into a crown ellipsoid (kVegetation, kFoliage)
//        of horizontal radius size[2] whose top is at size[0];
//  pole: cylinder (kPole, kMetal) with a lamp head box reaching 0.5 m along the heading;
//  bollard: cylinder (kBollard, kMetal);
//  bench: seat, two legs and a backrest (kBench, kWood); the length along the heading,
//         the backrest at the local -y side;
//  parked car: body box (kCarPaint), cabin with glass sides, front and back and a painted
//         roof, four wheels (kClothDark, the nearest albedo to rubber), all kVehicle; the
//         length along the heading.
void AddProp(WorldMesh& mesh, const Prop& prop, const MeshConfig& config = {});

}  // namespace navgraph::sim
