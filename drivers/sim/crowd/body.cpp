#include "sim/crowd/body.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "navgraph/base/random.hpp"
#include "navgraph/msgs/messages.hpp"

namespace navgraph::sim::crowd_internal {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// A periodic raised-cosine bump of phase φ (strides) centred at c, half-width hw.
double Bump(double phi, double c, double hw) {
  double d = std::abs(phi - c);
  d -= std::floor(d);
  d = std::min(d, 1.0 - d);
  return d < hw ? 0.5 * (1.0 + std::cos(std::numbers::pi * d / hw)) : 0.0;
}

Matrix3d RotZ(double a) {
  Matrix3d r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}
Matrix3d RotY(double a) {
  Matrix3d r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
Matrix3d RotX(double a) {
  Matrix3d r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}

// Places parts given in a local frame (origin `origin`, axes `rotation`) into the world.
class PartWriter {
 public:
  PartWriter(const Vector3d& origin, const Matrix3d& rotation, uint16_t label, uint32_t instance,
             std::vector<BodyPart>& out)
      : origin_(origin), rotation_(rotation), label_(label), instance_(instance), out_(out) {}

  // A unit shape scaled by `scale` along the columns of `axes`, centred at `centre`.
  void Add(Shape shape, const Vector3d& centre, const Matrix3d& axes, const Vector3d& scale,
           Material material) {
    BodyPart part;
    part.shape = shape;
    part.transform.leftCols<3>() = (rotation_ * axes * scale.asDiagonal()).cast<float>();
    part.transform.col(3) = (origin_ + rotation_ * centre).cast<float>();
    part.label = label_;
    part.instance = instance_;
    part.material = material;
    out_.push_back(part);
  }

  // A cylinder (or an ellipsoid) from p0 to p1 with radii rx, ry; rx along the direction of
  // `x_hint` made perpendicular to the segment.
  void Segment(Shape shape, const Vector3d& p0, const Vector3d& p1, double rx, double ry,
               const Vector3d& x_hint, Material material) {
    const Vector3d d = p1 - p0;
    const double len = d.norm();
    const Vector3d ez = len > 1e-9 ? Vector3d(d / len) : Vector3d::UnitZ();
    Vector3d ex = x_hint - x_hint.dot(ez) * ez;
    if (ex.norm() < 1e-6) ex = ez.unitOrthogonal();
    ex.normalize();
    Matrix3d axes;
    axes.col(0) = ex;
    axes.col(1) = ez.cross(ex);
    axes.col(2) = ez;
    Add(shape, 0.5 * (p0 + p1), axes, Vector3d(2 * rx, 2 * ry, len), material);
  }

 private:
  Vector3d origin_;
  Matrix3d rotation_;
  uint16_t label_;
  uint32_t instance_;
  std::vector<BodyPart>& out_;
};

}  // namespace

PedestrianBody SamplePedestrianBody(std::mt19937_64& rng) {
  PedestrianBody b;
  // Adult stature, men and women in equal shares (European adults: 1.76 ± 0.07 m,
  // 1.63 ± 0.065 m), clamped to 1.50–1.95 m.
  const bool man = base::Chance(rng, 0.5);
  b.height = std::clamp(base::Normal(rng, man ? 1.76 : 1.63, man ? 0.07 : 0.065), 1.50, 1.95);
  b.shoulder_width =
      std::clamp(0.259 * b.height * base::Normal(rng, man ? 1.04 : 0.97, 0.05), 0.38, 0.55);
  b.top = base::Chance(rng, 0.55) ? Material::kClothDark : Material::kClothLight;
  b.bottom = base::Chance(rng, 0.7) ? Material::kClothDark : Material::kClothLight;
  b.short_sleeves = base::Chance(rng, 0.3);
  b.sway_phase = base::Uniform(rng, 0.0, kTwoPi);
  b.sway_rate = base::Uniform(rng, 1.2, 2.2);  // 0.2–0.35 Hz postural sway
  return b;
}

Gait GaitFor(const PedestrianBody& body, double speed) {
  Gait g;
  if (!(speed > 0.05)) return g;
  // Walk ratio (Sekiya & Nagasaki 1998): step length = sqrt(v · 60 · WR); WR = 0.0064
  // m/(steps/min) at 1.70 m, proportional to the height. At 1.3 m/s: 0.71 m, 110 steps/min.
  const double walk_ratio = 0.0064 * body.height / 1.70;
  const double step = std::sqrt(speed * 60.0 * walk_ratio);
  g.stride_frequency = speed / (2.0 * step);
  // A step spans the hip's sweep: step ≈ leg · 2A, held to 20°–30°.
  const double leg = 0.530 * body.height;
  g.hip_amplitude = std::clamp(step / (2.0 * leg), 0.35, 0.52);
  g.knee_swing = std::clamp(1.05 * std::sqrt(speed / 1.3), 0.9, 1.15);  // ~60° at 1.3 m/s
  return g;
}

void AppendPedestrianParts(const PedestrianBody& body, const Gait& gait, const PedestrianPose& pose,
                           uint32_t instance, std::vector<BodyPart>& out) {
  const double h = body.height;
  const double w = std::clamp(pose.walk, 0.0, 1.0);
  const double phi = pose.phase;
  const double a_hip = gait.hip_amplitude;

  // Winter's segment lengths (fractions of the height).
  const double thigh = 0.245 * h, shin = 0.246 * h, ankle = 0.039 * h;
  const double r_thigh = 0.045 * h, r_shin = 0.030 * h;
  const double hip_width = 0.191 * h;
  const double leg_y = hip_width / 2 - r_thigh;
  const double upper_arm = 0.186 * h, forearm = 0.146 * h, hand = 0.108 * h;
  const double r_upper_arm = 0.024 * h, r_forearm = 0.019 * h;

  // Sagittal leg angles per side (0 right, 1 left, half a stride apart).
  double hip_angle[2], knee_angle[2], leg_height[2];
  for (int side = 0; side < 2; ++side) {
    const double ph = phi + 0.5 * side;
    hip_angle[side] = w * a_hip * (0.25 + std::cos(kTwoPi * (ph + 0.05)));
    knee_angle[side] = w * (0.26 * Bump(ph, 0.13, 0.12) + gait.knee_swing * Bump(ph, 0.72, 0.16)) +
                       (1.0 - w) * 0.05;
    const double shin_angle = hip_angle[side] - knee_angle[side];
    leg_height[side] = thigh * std::cos(hip_angle[side]) + (shin + ankle) * std::cos(shin_angle) +
                       r_shin * std::abs(std::sin(shin_angle));
  }
  // The stance leg (the longer one vertically) carries the hip: the vertical bob.
  const double hip_z = std::max(leg_height[0], leg_height[1]);
  const double sway_t = body.sway_rate * pose.time + body.sway_phase;
  const Vector3d hip_centre(0.0, -w * 0.012 * std::sin(kTwoPi * phi), hip_z);
  const double pitch = w * 0.06 + (1.0 - w) * 0.015 * std::sin(sway_t);
  const double roll =
      w * 0.02 * std::sin(kTwoPi * phi) + (1.0 - w) * 0.015 * std::sin(0.8 * sway_t + 1.0);
  const Matrix3d trunk = RotY(pitch) * RotX(roll);
  auto T = [&](const Vector3d& p) -> Vector3d { return hip_centre + trunk * p; };

  const Vector3d origin(pose.position.x(), pose.position.y(), pose.base_z);
  PartWriter parts(origin, RotZ(pose.heading), static_cast<uint16_t>(msgs::PointLabel::kPedestrian),
                   instance, out);
  const Vector3d fwd = Vector3d::UnitX();
  const Vector3d trunk_fwd = trunk * fwd;

  // Head, neck, torso, pelvis.
  parts.Add(Shape::kSphere, T({0.0, 0.0, 0.405 * h}), trunk, {0.115 * h, 0.09 * h, 0.13 * h},
            Material::kSkin);
  parts.Segment(Shape::kCylinder, T({0.0, 0.0, 0.28 * h}), T({0.0, 0.0, 0.35 * h}), 0.028 * h,
                0.028 * h, trunk_fwd, Material::kSkin);
  const double torso_half_width = std::max(body.shoulder_width / 2 - 2 * r_upper_arm, 0.08);
  parts.Segment(Shape::kCylinder, T({0.0, 0.0, 0.08 * h}), T({0.0, 0.0, 0.288 * h}), 0.065 * h,
                torso_half_width, trunk_fwd, body.top);
  parts.Segment(Shape::kCylinder, T({0.0, 0.0, -0.06 * h}), T({0.0, 0.0, 0.08 * h}), 0.06 * h,
                hip_width / 2, trunk_fwd, body.bottom);

  // Arms: each swings opposite to its own-side leg, i.e. with the other leg.
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? -1.0 : 1.0;  // right, left
    const double c = std::cos(kTwoPi * (phi + 0.5 * side + 0.05));
    const double swing = -w * 0.75 * a_hip * c + (1.0 - w) * 0.02 * std::sin(sway_t + side);
    const double elbow = 0.17 + w * (0.12 - 0.12 * c);
    const double abduction = 0.06;
    auto dir = [&](double a) {
      return Vector3d(std::sin(a) * std::cos(abduction), s * std::sin(abduction),
                      -std::cos(a) * std::cos(abduction));
    };
    const Vector3d shoulder(0.0, s * (body.shoulder_width / 2 - r_upper_arm),
                            0.288 * h - r_upper_arm);
    const Vector3d elbow_p = shoulder + upper_arm * dir(swing);
    const Vector3d wrist = elbow_p + forearm * dir(swing + elbow);
    const Vector3d fingertip = wrist + 0.9 * hand * dir(swing + elbow);
    parts.Segment(Shape::kCylinder, T(shoulder), T(elbow_p), r_upper_arm, r_upper_arm, trunk_fwd,
                  body.top);
    parts.Segment(Shape::kCylinder, T(elbow_p), T(wrist), r_forearm, r_forearm, trunk_fwd,
                  body.short_sleeves ? Material::kSkin : body.top);
    parts.Segment(Shape::kSphere, T(wrist), T(fingertip), 0.025 * h, 0.015 * h, trunk_fwd,
                  Material::kSkin);
  }

  // Legs, in the body frame (the pelvis stays upright under the trunk's small lean).
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? -1.0 : 1.0;
    const double shin_angle = hip_angle[side] - knee_angle[side];
    const Vector3d joint = hip_centre + Vector3d(0.0, s * leg_y, 0.0);
    const Vector3d knee =
        joint + thigh * Vector3d(std::sin(hip_angle[side]), 0.0, -std::cos(hip_angle[side]));
    const Vector3d shin_dir(std::sin(shin_angle), 0.0, -std::cos(shin_angle));
    parts.Segment(Shape::kCylinder, joint, knee, r_thigh, r_thigh, fwd, body.bottom);
    parts.Segment(Shape::kCylinder, knee, knee + (shin + ankle) * shin_dir, r_shin, r_shin, fwd,
                  body.bottom);
  }
}

CarBody SampleCarBody(std::mt19937_64& rng) {
  CarBody c;
  c.length = base::Uniform(rng, 4.0, 4.9);
  c.width = base::Uniform(rng, 1.7, 1.9);
  c.height = base::Uniform(rng, 1.4, 1.65);
  return c;
}

void AppendCarParts(const CarBody& car, const Vector2d& position, double base_z, double heading,
                    uint32_t instance, std::vector<BodyPart>& out) {
  PartWriter parts(Vector3d(position.x(), position.y(), base_z), RotZ(heading),
                   static_cast<uint16_t>(msgs::PointLabel::kVehicle), instance, out);
  const double clearance = 0.15;
  const double body_top = clearance + 0.55 * (car.height - clearance);
  parts.Add(Shape::kBox, {0.0, 0.0, 0.5 * (clearance + body_top)}, Matrix3d::Identity(),
            {car.length, car.width, body_top - clearance}, Material::kCarPaint);
  parts.Add(Shape::kBox, {-0.05 * car.length, 0.0, 0.5 * (body_top + car.height)},
            Matrix3d::Identity(), {0.5 * car.length, 0.88 * car.width, car.height - body_top},
            Material::kGlass);
}

}  // namespace navgraph::sim::crowd_internal
