#pragma once

// Rigid transforms, maplab style: T_A_B maps points from frame B to frame A, p_A = T_A_B * p_B,
// and T_A_C = T_A_B * T_B_C. Stored as a unit quaternion and a translation (no Sophus in Debian).
//
// Tangent vectors are xi = [rho; phi] (translation part first, Sophus' order), with
//   Exp(xi) = [ExpSO3(phi), Jl(phi) * rho],   Log(T) = [Jl^-1(phi) * t; phi],  phi = LogSO3(q).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "shared/core/so3.h"

namespace longmap::core {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

class SE3 {
 public:
  SE3() : q_(Eigen::Quaterniond::Identity()), t_(Eigen::Vector3d::Zero()) {}
  // q is normalized here, so a pose read from a file with 6 decimals stays a rotation.
  SE3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) : q_(q.normalized()), t_(t) {}
  SE3(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) : q_(Eigen::Quaterniond(R)), t_(t) {
    q_.normalize();
  }
  static SE3 Identity() { return {}; }
  // Top-left block projected onto SO(3) first: matrices from text files are rarely orthonormal.
  static SE3 FromMatrix(const Eigen::Matrix4d& T);

  const Eigen::Quaterniond& q() const { return q_; }
  const Eigen::Vector3d& t() const { return t_; }
  Eigen::Matrix3d R() const { return q_.toRotationMatrix(); }
  Eigen::Matrix4d Matrix() const;
  Eigen::Matrix<double, 3, 4> Matrix3x4() const;

  SE3 operator*(const SE3& other) const { return {q_ * other.q_, q_ * other.t_ + t_}; }
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return q_ * p + t_; }
  SE3 Inverse() const {
    const Eigen::Quaterniond q_inv = q_.conjugate();
    return {q_inv, -(q_inv * t_)};
  }

  static SE3 Exp(const Vector6d& xi);
  Vector6d Log() const;
  // Ad_T with T * Exp(xi) = Exp(Ad_T * xi) * T, for xi = [rho; phi]: [[R, t^ R], [0, R]].
  Matrix6d Adjoint() const;

 private:
  Eigen::Quaterniond q_;
  Eigen::Vector3d t_;
};

// SE(3) Jacobians of Log, xi = [rho; phi]:
//   Log(Exp(xi) * Exp(d)) ~= xi + Jr^-1(xi) * d,   Log(Exp(d) * Exp(xi)) ~= xi + Jl^-1(xi) * d.
// With Jl the SO(3) left Jacobian (so3.h), Barfoot (2017, eq. 7.86):
//   Jl_SE3(xi) = [Jl(phi), Q(rho, phi); 0, Jl(phi)],  Jl_SE3^-1 = [Jl^-1, -Jl^-1 Q Jl^-1; 0, Jl^-1]
//   Q = 1/2 P + a (F P + P F + F P F) + b (F F P + P F F - 3 F P F) + c (F P F F + F F P F)
//   P = Hat(rho), F = Hat(phi), a = (t - sin t) / t^3, b = (t^2 + 2 cos t - 2) / (2 t^4),
//   c = (2 t - 3 sin t + t cos t) / (2 t^5), t = |phi|; small t: a = 1/6, b = 1/24, c = 1/120.
// and Jr_SE3(xi) = Jl_SE3(-xi).
Matrix6d LeftJacobianInverseSE3(const Vector6d& xi);
Matrix6d RightJacobianInverseSE3(const Vector6d& xi);

// Pose between a (alpha = 0) and b (alpha = 1): slerp on the rotation, linear on the translation.
// This is the interpolation of a trajectory sampled in a fixed frame (constant linear and angular
// velocity between samples), not the screw-motion geodesic a * Exp(alpha * Log(a^-1 b)).
SE3 Interpolate(const SE3& a, const SE3& b, double alpha);

// Rotation angle (rad) and translation distance (m) between two poses, for tests and gating.
double RotationDistance(const SE3& a, const SE3& b);
double TranslationDistance(const SE3& a, const SE3& b);

}  // namespace longmap::core
