#pragma once

// The world mesh the LIDAR is ray-cast against (docs/simulator.md, "Mesh"), built from a
// WorldDescription. It carries what the paper's obstacle grid must find (Sec. 4.2): walls
// ("obstacles with large height change"), kerbs of 0.10–0.15 m ("obstacles with little
// height change") and road surfaces of different materials (asphalt, paving, grass,
// gravel, paint) for the intensity cue.
//
// The ground is rasterised, not built from polygons. Every cell of a grid (ground_cell)
// gets one class, by priority:
//   building (plain ground, its floor) > carriageway (kRoad; kCrossing on a zebra stripe)
//   > sidewalk band (kSidewalk at the road's kerb_height; the highest where bands overlap;
//     flush at a crossing, see dropped_kerbs) > pedestrian way (kSidewalk, flush)
//   > area (grass kGrass, gravel kGravel, paving kGround, asphalt kRoad, paint kCrossing, at
//     its elevation; the last area listed wins) > plain ground (kGround).
// Runs of cells of the same surface are merged greedily into rectangles, and a vertical
// face (kCurb, kConcrete, facing the lower side) is put on every cell edge where the two
// sides differ in height — none against a building, whose wall stands there — merged into
// long runs. One layer of cells cannot overlap itself, so overlapping or duplicate OSM
// ways, self-touching polygons and junctions of any shape give a ground without holes or
// z-fighting, which a vector union of buffered roads does not guarantee on such input.
// The price: a kerb not parallel to a grid axis is a staircase of one cell (the kerb line
// is within half a cell of the true one) and costs more triangles. The grid is worked in
// square tiles with a one-cell margin, so memory does not grow with the world.
// Measured (RelWithDebInfo, one core): a 600 m × 600 m grid city (136 buildings, 15
// roads, 518 props) gives 272 k triangles in 0.5 s; a 1 km × 1 km world of 60 winding
// roads and 400 turned buildings 1.1 M triangles (250 k ground, 280 k kerb, 565 k walls)
// in 1.7 s, 85 MB peak.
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
  // [m] height of the plain ground (and the floors under buildings). At 0 a sidewalk is a
  // raised slab with a step at its back edge too; at the kerb height (0.12) its back edge
  // is flush with the ground behind and a road without sidewalks has a kerb instead.
  double ground_elevation = 0.0;
  double max_ground_cells = 2e9;  // refuse worlds whose grid exceeds this many cells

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
  // Flat roofs at the building height (kBuilding, kConcrete): the footprint ear-clipped
  // where it is a simple ring without holes, else (courtyards, self-crossing OSM rings) the
  // footprint's raster cells, stepped like a diagonal kerb. The ground raster runs on under
  // every building as plain ground (its floor), so a vertical ray always hits the ground
  // even with roofs off.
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
