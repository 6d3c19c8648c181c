#pragma once

// Pedestrians and moving cars (docs/simulator.md, "Crowd"): articulated people walking
// along sidewalks and across roads at crossings, standing still, walking in groups of
// 2–3, standing next to walls, trees and poles (the cases of the paper's PCA split,
// Sec. 4.1), and cars driving along roads. Seeded; the state advances in fixed steps, so
// a run gives the same crowd whatever the pattern of AdvanceTo calls.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "sim/world/world.hpp"

namespace navgraph::sim {

// Unit shapes the body parts are made of, centred at the origin: a box [-0.5, 0.5]^3, a
// cylinder of radius 0.5 along z from -0.5 to 0.5, a sphere of radius 0.5 (an
// ellipsoid once scaled).
enum class Shape : uint8_t { kBox, kCylinder, kSphere };

// Parts per actor, in this order. A pedestrian: head, neck, torso, pelvis, then per arm
// (right, left) upper arm, forearm, hand, then per leg (right, left) thigh, shin (to the
// sole). A car: body, cabin.
inline constexpr int kPartsPerPedestrian = 14;
inline constexpr int kPartsPerCar = 2;

struct BodyPart {
  Shape shape = Shape::kBox;
  // Unit shape -> world: x_world = transform * [x_unit; 1] (rotation × scale, translation).
  Eigen::Matrix<float, 3, 4> transform = Eigen::Matrix<float, 3, 4>::Zero();
  uint16_t label = 0;     // msgs::PointLabel (kPedestrian, kVehicle)
  uint32_t instance = 0;  // kDynamicInstanceBase + actor index
  Material material = Material::kClothDark;
};

enum class ActorKind : uint8_t { kPedestrian, kCar };
enum class Activity : uint8_t {
  kWalking,     // along a sidewalk, plaza or park path
  kCrossing,    // across a road at a crossing
  kStanding,    // still, in the open
  kNextToWall,  // still, next to a wall (0.2–0.3 m), a tree or a pole (0.3–0.5 m)
  kDriving,     // a car on a road
};

struct ActorState {
  uint32_t instance = 0;
  ActorKind kind = ActorKind::kPedestrian;
  Activity activity = Activity::kWalking;
  int32_t group = -1;                                  // walking group id, -1 alone
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // [m], on the ground
  double base_z = 0.0;                                 // [m], the surface under it
  double heading = 0.0;                                // [rad]
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  // [m/s]
  double height = 1.7;                                 // [m] (a car: its height)
  double width = 0.5;                                  // [m] shoulder width (a car: its width)
};

struct CrowdConfig {
  uint64_t seed = 1;
  int pedestrians = 40;      // in all
  double near_route = 25.0;  // [m]: this many spawn within this distance of the route
  double group_share = 0.3;  // share of pedestrians walking in groups of 2–3
  double standing_share = 0.2;
  double next_to_object_share = 0.15;  // standing next to walls, trees, poles
  double crossing_share = 0.15;        // who cross roads at crossings
  int moving_cars = 4;
  double time_step = 0.01;  // [s] of the fixed internal step
};

// "" or one message per violated constraint, naming the field.
std::string Validate(const CrowdConfig& config);

class Crowd {
 public:
  // `route` is the robot's route (where the crowd gathers); may be empty.
  Crowd(const WorldDescription& world, std::span<const Eigen::Vector2d> route,
        const CrowdConfig& config);
  ~Crowd();
  Crowd(Crowd&&) noexcept;
  Crowd& operator=(Crowd&&) noexcept;

  // Advances to time t [s] (t ≥ time()). Movement is computed in steps of
  // config.time_step from t = 0; the body pose at t interpolates within the last step.
  void AdvanceTo(double t);
  double time() const;

  // The body parts of every actor at time(), appended to `out`.
  void Parts(std::vector<BodyPart>& out) const;
  // The state of every actor at time(), appended to `out` (ground-truth tracks).
  void States(std::vector<ActorState>& out) const;
  size_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navgraph::sim
