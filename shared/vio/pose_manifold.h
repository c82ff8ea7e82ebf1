#pragma once

// The pose parameter block of every Ceres problem in vio/: T_M_I stored as 7 doubles
// [p_x, p_y, p_z, q_x, q_y, q_z, q_w] (Eigen's quaternion coefficient order), perturbed on the
// right, matching the error state of ImuPreintegration::Residual:
//   Plus([p, q], [dp, dphi]) = [p + dp, q * Exp(dphi)]
//   Minus([p1, q1], [p0, q0]) = [p1 - p0, Log(q0^-1 q1)]
//
// Ceres asks cost functions for Jacobians with respect to the 7 ambient coordinates and multiplies
// them by PlusJacobian (7 x 6) itself. Our factors compute the tangent Jacobian J_t (rows x 6)
// analytically, so they hand Ceres J_a = J_t * P^+, with P^+ the pseudo-inverse of PlusJacobian.
// For a unit quaternion the quaternion block of P is 1/2 [w I + Hat(v); -v^T], whose columns are
// orthogonal with norm 1/2, so P^T P = I / 4 (translation block: I) and P^+ = (P^T P)^-1 P^T is
// exact and cheap; then J_a * P = J_t * P^+ P = J_t exactly, and Ceres sees our tangent Jacobian.

#include <ceres/manifold.h>
#include <Eigen/Core>

#include "shared/core/se3.h"

namespace longmap::vio {

inline constexpr int kPoseAmbientSize = 7;
inline constexpr int kPoseTangentSize = 6;

using PoseBlock = Eigen::Matrix<double, kPoseAmbientSize, 1>;
using RowMajorJacobian = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

PoseBlock ToPoseBlock(const core::SE3& T);
core::SE3 FromPoseBlock(const double* block);

class PoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPoseAmbientSize; }
  int TangentSize() const override { return kPoseTangentSize; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

// P = d Plus(x, delta) / d delta at delta = 0 (7 x 6) and its pseudo-inverse P^+ (6 x 7).
Eigen::Matrix<double, 7, 6> PosePlusJacobian(const double* x);
Eigen::Matrix<double, 6, 7> PosePlusJacobianPseudoInverse(const double* x);

// Writes J_ambient = J_tangent * P^+(x) into a row-major rows x 7 buffer (Ceres' layout).
// P^+ = [I 0; 0 2 [w I - Hat(v) | -v]] (the transpose of P's quaternion block, times 4), so
//   J_ambient = [J_p | 2 J_phi (w I - Hat(v)) | -2 J_phi v]
// without forming P^+ nor multiplying by its zero blocks (every visual term does this per
// evaluation).
template <int Rows>
void LiftPoseJacobian(const double* x, const Eigen::Matrix<double, Rows, 6>& J_tangent,
                      double* J_ambient) {
  const double w = x[6];
  const Eigen::Vector3d v(x[3], x[4], x[5]);
  Eigen::Matrix3d Q = w * Eigen::Matrix3d::Identity();  // w I - Hat(v)
  Q(0, 1) = v.z();
  Q(0, 2) = -v.y();
  Q(1, 0) = -v.z();
  Q(1, 2) = v.x();
  Q(2, 0) = v.y();
  Q(2, 1) = -v.x();
  const Eigen::Matrix<double, Rows, 3> J_phi2 = 2.0 * J_tangent.template rightCols<3>();
  Eigen::Map<Eigen::Matrix<double, Rows, 7, Eigen::RowMajor>> J{J_ambient};
  J.template leftCols<3>() = J_tangent.template leftCols<3>();
  J.template middleCols<3>(3) = J_phi2 * Q;
  J.col(6) = -J_phi2 * v;
}

}  // namespace longmap::vio
