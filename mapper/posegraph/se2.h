#pragma once

// Planar poses for 2D pose graphs. A PoseGraph keeps every pose as a core::SE3; a 2D graph's poses
// are planar ones (z = 0, rotation about z only), and the 2D optimizer works on [x, y, theta]
// taken from them. This header is the exact conversion both ways plus the SE(2) group operations,
// with theta always wrapped to [-pi, pi).

#include <cmath>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/so3.h"

namespace longmap::posegraph {

// The angle in [-pi, pi) that equals theta_rad modulo 2 pi.
inline double WrapAngle(double theta_rad) {
  const double wrapped = std::remainder(theta_rad, 2.0 * M_PI);  // in [-pi, pi]
  return wrapped >= M_PI ? wrapped - 2.0 * M_PI : wrapped;
}

// T_A_B in the plane: p_A = R(theta) p_B + t.
struct Pose2 {
  Eigen::Vector2d t = Eigen::Vector2d::Zero();
  double theta_rad = 0.0;

  static Eigen::Matrix2d Rotation(double theta_rad) {
    const double c = std::cos(theta_rad), s = std::sin(theta_rad);
    return (Eigen::Matrix2d() << c, -s, s, c).finished();
  }
  Eigen::Matrix2d R() const { return Rotation(theta_rad); }
  Pose2 operator*(const Pose2& other) const {
    return {t + R() * other.t, WrapAngle(theta_rad + other.theta_rad)};
  }
  Pose2 Inverse() const { return {-(R().transpose() * t), WrapAngle(-theta_rad)}; }
  // [x, y, theta], the 2D optimizer's parameter block.
  Eigen::Vector3d Vector() const { return {t.x(), t.y(), theta_rad}; }
  static Pose2 FromVector(const Eigen::Vector3d& v) { return {v.head<2>(), WrapAngle(v.z())}; }

  // The planar part of T: x, y and the yaw of R (z, roll and pitch are dropped).
  static Pose2 FromSE3(const core::SE3& T) {
    return {T.t().head<2>(), WrapAngle(core::YawOf(T.R()))};
  }
  core::SE3 ToSE3() const {
    return core::SE3(core::RotationZ(theta_rad), Eigen::Vector3d(t.x(), t.y(), 0.0));
  }
};

// A 2D edge's 3x3 information over [x, y, theta] lives in rows and columns {0, 1, 5} of the 6x6
// information of PoseGraphEdge (the [rho; phi] order: x, y and the z rotation); the rest is zero.
inline constexpr int kPlanarIndices[3] = {0, 1, 5};

inline Eigen::Matrix3d PlanarBlock(const core::Matrix6d& information) {
  Eigen::Matrix3d block;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) block(r, c) = information(kPlanarIndices[r], kPlanarIndices[c]);
  }
  return block;
}

inline core::Matrix6d FromPlanarBlock(const Eigen::Matrix3d& block) {
  core::Matrix6d information = core::Matrix6d::Zero();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) information(kPlanarIndices[r], kPlanarIndices[c]) = block(r, c);
  }
  return information;
}

}  // namespace longmap::posegraph
