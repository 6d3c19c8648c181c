#pragma once

// The edge error of graph-based SLAM (paper Sec. 5.1, Eq. 3-9) in g2o's definition,
// its analytic Jacobians and the manifold update, for SE(2) and SE(3). Inline: the
// optimiser's inner loop calls these once per edge and iteration.
//
// Error of an edge a→b with measurement Z: e = t2v(E), E = Z⁻¹·Xa⁻¹·Xb.
// Update: X ⊕ Δ = X·v2t(Δ) (right-multiplied); the Jacobians are ∂e/∂Δ at Δ = 0.
// SE(3): t2v(E) = [t_E; vec(q_E)] with q_E's sign chosen so that w ≥ 0; v2t(Δ) for
// Δ = [dt; dq] is the pose (dt, q = (√(1−|dq|²), dq)).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "mapping/pose_graph.hpp"
#include "navgraph/base/angle.hpp"

namespace navgraph::mapping {

// ---- SE(2) ------------------------------------------------------------------------

inline Se2::State MakeSe2(double x, double y, double theta) {
  Se2::State s;
  s.t = {x, y};
  s.theta = base::WrapAngle(theta);
  s.c = std::cos(s.theta);
  s.s = std::sin(s.theta);
  return s;
}

inline Eigen::Vector2d Rotate(const Se2::State& a, const Eigen::Vector2d& v) {
  return {a.c * v.x() - a.s * v.y(), a.s * v.x() + a.c * v.y()};
}
inline Eigen::Vector2d RotateT(const Se2::State& a, const Eigen::Vector2d& v) {
  return {a.c * v.x() + a.s * v.y(), -a.s * v.x() + a.c * v.y()};
}

// cos and sin are recomputed from the normalised angle, so that a state is a function
// of (x, y, θ) alone (a file written and read back is the same state).
inline Se2::State Compose(const Se2::State& a, const Se2::State& b) {
  const Eigen::Vector2d t = a.t + Rotate(a, b.t);
  return MakeSe2(t.x(), t.y(), a.theta + b.theta);
}

inline Se2::State Inverse(const Se2::State& a) {
  const Eigen::Vector2d t = -RotateT(a, a.t);
  return MakeSe2(t.x(), t.y(), -a.theta);
}

// X ⊕ Δ = X·v2t(Δ), Δ = [dx, dy, dθ] in the frame of X.
inline Se2::State Oplus(const Se2::State& x, const double* d) {
  return Compose(x, MakeSe2(d[0], d[1], d[2]));
}

// e = t2v(Z⁻¹·Xa⁻¹·Xb); `z_inv` is Z⁻¹ (precomputed once per edge).
inline Eigen::Vector3d EdgeError(const Se2::State& z_inv, const Se2::State& a,
                                 const Se2::State& b) {
  const Eigen::Vector2d tp = RotateT(a, b.t - a.t);
  const Eigen::Vector2d te = Rotate(z_inv, tp) + z_inv.t;
  return {te.x(), te.y(), base::WrapAngle(z_inv.theta + b.theta - a.theta)};
}

// The error and its Jacobians with respect to Δa and Δb.
// With P = Xa⁻¹Xb, A = Z⁻¹: E·v2t(Δb) gives Jb = [R_E 0; 0 1];
// Z⁻¹·v2t(Δa)⁻¹·P gives Ja = [−R_A  −R_A·J·t_P; 0 0 −1], J = [0 −1; 1 0].
inline void Linearize(const Se2::State& z_inv, const Se2::State& a, const Se2::State& b,
                      Eigen::Vector3d* e, Eigen::Matrix3d* ja, Eigen::Matrix3d* jb) {
  const Eigen::Vector2d tp = RotateT(a, b.t - a.t);
  const Eigen::Vector2d te = Rotate(z_inv, tp) + z_inv.t;
  *e = {te.x(), te.y(), base::WrapAngle(z_inv.theta + b.theta - a.theta)};
  const double ca = z_inv.c, sa = z_inv.s;
  // R_E = R_A·R_P, R_P = Ra⁻¹·Rb.
  const double cp = a.c * b.c + a.s * b.s, sp = a.c * b.s - a.s * b.c;
  const double ce = ca * cp - sa * sp, se = sa * cp + ca * sp;
  // −R_A·J·t_P = −R_A·(−tp.y, tp.x).
  const Eigen::Vector2d rjt = Rotate(z_inv, Eigen::Vector2d(-tp.y(), tp.x()));
  *ja << -ca, sa, -rjt.x(),  //
      -sa, -ca, -rjt.y(),    //
      0.0, 0.0, -1.0;
  *jb << ce, -se, 0.0,  //
      se, ce, 0.0,      //
      0.0, 0.0, 1.0;
}

// ---- SE(3) ------------------------------------------------------------------------

inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return m;
}

inline Se3::State Compose(const Se3::State& a, const Se3::State& b) {
  Se3::State r;
  r.t = a.t + a.q * b.t;
  r.q = a.q * b.q;
  return r;
}

inline Se3::State Inverse(const Se3::State& a) {
  Se3::State r;
  r.q = a.q.conjugate();
  r.t = -(r.q * a.t);
  return r;
}

// g2o's compact quaternion: (√(1−|v|²), v); a vector longer than 1 maps to the
// half-turn about its direction.
inline Eigen::Quaterniond FromVectorPart(const Eigen::Vector3d& v) {
  const double n2 = v.squaredNorm();
  if (n2 >= 1.0) {
    const Eigen::Vector3d u = v / std::sqrt(n2);
    return Eigen::Quaterniond(0.0, u.x(), u.y(), u.z());
  }
  return Eigen::Quaterniond(std::sqrt(1.0 - n2), v.x(), v.y(), v.z());
}

// X ⊕ Δ = X·v2t(Δ), Δ = [dt; dq] in the frame of X.
inline Se3::State Oplus(const Se3::State& x, const double* d) {
  Se3::State r;
  const Eigen::Vector3d dt(d[0], d[1], d[2]);
  r.t = x.t + x.q * dt;
  r.q = x.q * FromVectorPart(Eigen::Vector3d(d[3], d[4], d[5]));
  r.q.normalize();
  return r;
}

// t2v(E) = [t_E; vec(±q_E)], the sign so that w ≥ 0 (g2o's toVectorMQT).
inline Eigen::Matrix<double, 6, 1> EdgeError(const Se3::State& z_inv, const Se3::State& a,
                                             const Se3::State& b) {
  const Eigen::Quaterniond qa_inv = a.q.conjugate();
  const Eigen::Vector3d tp = qa_inv * (b.t - a.t);
  Eigen::Quaterniond qe = z_inv.q * (qa_inv * b.q);
  const Eigen::Vector3d te = z_inv.q * tp + z_inv.t;
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = te;
  e.tail<3>() = qe.w() < 0.0 ? Eigen::Vector3d(-qe.vec()) : Eigen::Vector3d(qe.vec());
  return e;
}

// The error and its Jacobians with respect to Δa and Δb. With A = Z⁻¹ and q_E = (w, v)
// after the sign normalisation:
//   Jb = [R_E 0; 0 wI + [v]×]                    (E·v2t(Δb))
//   Ja = [−R_A  2[t_E − t_A]×R_A; 0  −(wI − [v]×)R_A]   (A·v2t(Δa)⁻¹·A⁻¹·E)
// The Jacobian blocks' zero parts are left to the caller (they are constant).
inline void Linearize(const Se3::State& z_inv, const Se3::State& a, const Se3::State& b,
                      Eigen::Matrix<double, 6, 1>* e, Eigen::Matrix<double, 6, 6>* ja,
                      Eigen::Matrix<double, 6, 6>* jb) {
  const Eigen::Quaterniond qa_inv = a.q.conjugate();
  const Eigen::Vector3d tp = qa_inv * (b.t - a.t);
  Eigen::Quaterniond qe = z_inv.q * (qa_inv * b.q);
  if (qe.w() < 0.0) qe.coeffs() = -qe.coeffs();
  const Eigen::Vector3d te = z_inv.q * tp + z_inv.t;
  e->head<3>() = te;
  e->tail<3>() = qe.vec();
  const Eigen::Matrix3d ra = z_inv.q.toRotationMatrix();
  const Eigen::Matrix3d re = qe.toRotationMatrix();
  const double w = qe.w();
  const Eigen::Matrix3d sv = Skew(qe.vec());
  ja->setZero();
  jb->setZero();
  ja->topLeftCorner<3, 3>() = -ra;
  ja->topRightCorner<3, 3>() = 2.0 * Skew(te - z_inv.t) * ra;
  ja->bottomRightCorner<3, 3>() = -(w * Eigen::Matrix3d::Identity() - sv) * ra;
  jb->topLeftCorner<3, 3>() = re;
  jb->bottomRightCorner<3, 3>() = w * Eigen::Matrix3d::Identity() + sv;
}

}  // namespace navgraph::mapping
