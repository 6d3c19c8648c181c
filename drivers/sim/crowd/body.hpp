#pragma once

// The articulated pedestrian (14 parts) and the car (2 parts) as unit shapes.
//
// Segment lengths are fractions of the body height after Winter (Biomechanics and Motor
// Control of Human Movement, 4th ed., 2009, Fig. 4.1): hip 0.530 H, knee 0.285 H, ankle
// 0.039 H, shoulder 0.818 H, chin 0.870 H, upper arm 0.186 H, forearm 0.146 H, hand
// 0.108 H, hip width 0.191 H, shoulder width 0.259 H. The gait follows the sagittal joint
// angles of normal walking (Winter 2009, Ch. 1 and Perry & Burnfield, Gait Analysis, 2010):
// the hip flexes ~+30° at heel strike and extends ~-10° to -15° at toe-off, the knee
// flexes ~15° in loading and ~60° in swing (peak at ~72 % of the stride), the arms swing
// opposite to the legs. Step length and cadence come from the walk ratio (step length /
// step rate), nearly constant over walking speeds: 0.0064 m/(steps/min) for adults
// (Sekiya & Nagasaki 1998, Gait & Posture 7:225–227), scaled with the height.

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <vector>

#include "sim/crowd/crowd.hpp"

namespace navgraph::sim::crowd_internal {

inline constexpr int kPedestrianParts = kPartsPerPedestrian;
inline constexpr int kCarParts = kPartsPerCar;

struct PedestrianBody {
  double height = 1.7;           // [m]
  double shoulder_width = 0.45;  // [m], outer width across the upper arms
  Material top = Material::kClothDark;
  Material bottom = Material::kClothDark;
  bool short_sleeves = false;  // forearms of skin
  double sway_phase = 0.0;     // [rad] of the standing sway
  double sway_rate = 1.5;      // [rad/s]
};

PedestrianBody SamplePedestrianBody(std::mt19937_64& rng);

// The gait at a walking speed: stride frequency and joint amplitudes.
struct Gait {
  double stride_frequency = 0.0;  // [1/s], two steps
  double hip_amplitude = 0.0;     // [rad]
  double knee_swing = 0.0;        // [rad], peak knee flexion in swing
};
Gait GaitFor(const PedestrianBody& body, double speed);

// The pose of one moment.
struct PedestrianPose {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double base_z = 0.0;
  double heading = 0.0;
  double phase = 0.0;  // gait phase in strides (the right heel strikes at integers)
  double walk = 0.0;   // 1 walking, 0 standing; blends the gait into the standing pose
  double time = 0.0;   // [s], drives the standing sway
};

void AppendPedestrianParts(const PedestrianBody& body, const Gait& gait, const PedestrianPose& pose,
                           uint32_t instance, std::vector<BodyPart>& out);

struct CarBody {
  double length = 4.5;
  double width = 1.8;
  double height = 1.5;
};
CarBody SampleCarBody(std::mt19937_64& rng);
void AppendCarParts(const CarBody& car, const Eigen::Vector2d& position, double base_z,
                    double heading, uint32_t instance, std::vector<BodyPart>& out);

}  // namespace navgraph::sim::crowd_internal
