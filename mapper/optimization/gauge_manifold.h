#pragma once

// The gauge of a visual-inertial problem: with gravity known, position (3) and yaw about gravity
// (1) are unobservable (Forster 2017 sec. VIII; maplab fixes "position and yaw of the first vertex
// of each co-observation cluster"). We fix them exactly on one vertex pose with this manifold: the
// pose block stays [t, q_xyzw] (so every factor of vio/ and mapper/ applies unchanged) but only
// roll and pitch move. With R = Rz(yaw) Ry(pitch) Rx(roll) (ZYX, yaw = core::YawOf(R)):
//   Plus([t, q], [d_roll, d_pitch]) = [t, Rz(yaw) Ry(pitch + d_pitch) Rx(roll + d_roll)]
// so t and yaw are unchanged to round-off, not only to first order as a tangent-space projection
// would give. Singular at pitch = +-90 deg (gimbal lock), which a gravity-aligned robot's first
// pose never reaches; the builder refuses such a pose.

#include <ceres/manifold.h>
#include <Eigen/Core>

namespace longmap::optimization {

class PositionYawFixedManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 2; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// Roll, pitch and yaw (rad) of R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d RollPitchYaw(const Eigen::Matrix3d& R);

}  // namespace longmap::optimization
