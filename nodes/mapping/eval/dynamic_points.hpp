#pragma once

// Points of moving actors left in a map (docs/mapping-eval.md, "Pedestrian points"): the
// human remover of paper Sec. 2.3 should keep walkers out of the 3D map; this counts what
// it left in, against the simulator's actor tracks (ground_truth/actors.csv).
//
// Definition. A map point is a pedestrian point when
//   (a) it lies inside the box of some pedestrian at some recorded time (the tracks are
//       10 Hz samples; the map has no time per point, so any time counts), the box being
//       the actor's footprint — width across its heading, max(width, pedestrian_depth)
//       along it (a stride reaches beyond the shoulders) — and height from its base_z,
//       all grown by `margin` on every side; and
//   (b) it is farther than min_surface_distance from every static surface of the true
//       world (a point on the ground under a person's feet or on the wall they lean on is
//       the map's, not the person's).
// Moving cars likewise (kind "car"; the CSV gives width and height only, so the length is
// car_length_ratio × width: the simulator's cars are 4.5 m × 1.8 m). A point inside
// several actors' boxes counts once, and each of those actors counts as having
// contributed.
//
// Efficiency: the boxes (consecutive samples of an actor that barely moved merged into
// one) are entered into a 2D hash grid of `cell` metres by their footprint's bounds; a
// point tests only the boxes of its cell.
//
// Thread-compatible: the functions keep no state.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navgraph::mapping {

enum class ActorType : uint8_t { kPedestrian, kCar };

// One row of actors.csv.
struct ActorSample {
  int64_t stamp_ns = 0;
  uint32_t id = 0;
  ActorType type = ActorType::kPedestrian;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // [m] x, y on the ground, z = base_z
  double heading = 0.0;                                // [rad]
  double height = 1.7;                                 // [m]
  double width = 0.5;                                  // [m] shoulders (a car: its width)
};

// The simulator's actors.csv (header "stamp_ns,id,kind,activity,group,x,y,z,heading,vx,vy,
// height,width"; columns found by name, extra columns ignored). Throws std::runtime_error
// "<source>:<line>: <problem>" for a missing column, a wrong field count, a value that is
// not a number, or a kind other than pedestrian/car.
std::vector<ActorSample> ParseActorsCsv(std::string_view text, const std::string& source);
std::vector<ActorSample> ReadActorsCsv(const std::filesystem::path& path);

struct DynamicPointsConfig {
  float margin = 0.1f;                 // [m] grown on every side of an actor's box
  float min_surface_distance = 0.15f;  // [m] (b) above: nearer points belong to the world
  float pedestrian_depth = 0.8f;       // [m] least extent of a pedestrian along its heading
  float car_length_ratio = 2.5f;       // car length / width (the CSV has no length)
  bool include_cars = true;            // also count points of moving cars
  float cell = 2.0f;                   // [m] edge of the index's grid cells
  // [m], [rad]: consecutive samples of an actor closer than this make one box.
  float merge_distance = 0.02f;
  float merge_heading = 0.02f;
};

// "" if usable, else one "<field> = <value>. Violated constraint: <constraint>" per line.
std::string Validate(const DynamicPointsConfig& config);

struct DynamicPointsResult {
  size_t points = 0;      // map points given
  size_t candidates = 0;  // farther than min_surface_distance from the world
  size_t pedestrian_points = 0;
  double pedestrian_share = 0.0;  // of all map points
  size_t pedestrians_hit = 0;     // distinct pedestrians with at least one point
  size_t pedestrians_in_truth = 0;
  size_t car_points = 0;
  double car_share = 0.0;
  size_t cars_hit = 0;
  size_t cars_in_truth = 0;
  size_t boxes = 0;                          // indexed boxes after merging
  std::vector<uint32_t> pedestrian_indices;  // into the points, ascending
  std::vector<uint32_t> car_indices;
};

// `surface_distance[i]` is point i's distance to the static world (inf if beyond the
// query's reach); its size must equal the points'. Throws std::invalid_argument for an
// invalid config or mismatched sizes.
DynamicPointsResult FindDynamicPoints(std::span<const Eigen::Vector3f> points,
                                      std::span<const float> surface_distance,
                                      std::span<const ActorSample> actors,
                                      const DynamicPointsConfig& config = {});

}  // namespace navgraph::mapping
