#include "shared/vio/pose_manifold.h"

#include <Eigen/Geometry>

#include "shared/core/so3.h"

namespace longmap::vio {

PoseBlock ToPoseBlock(const core::SE3& T) {
  PoseBlock b;
  b.head<3>() = T.t();
  b.tail<4>() = T.q().coeffs();
  return b;
}

core::SE3 FromPoseBlock(const double* block) {
  return core::SE3(Eigen::Quaterniond(block[6], block[3], block[4], block[5]),
                   Eigen::Vector3d(block[0], block[1], block[2]));
}

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  Eigen::Map<const Eigen::Vector3d> p(x);
  Eigen::Map<const Eigen::Quaterniond> q(x + 3);
  Eigen::Map<const Eigen::Vector3d> dp(delta);
  Eigen::Map<const Eigen::Vector3d> dphi(delta + 3);
  Eigen::Map<Eigen::Vector3d> p_out(x_plus_delta);
  Eigen::Map<Eigen::Quaterniond> q_out(x_plus_delta + 3);
  p_out = p + dp;
  q_out = (q * core::ExpSO3(dphi)).normalized();
  return true;
}

Eigen::Matrix<double, 7, 6> PosePlusJacobian(const double* x) {
  // d (q * [dphi / 2, 1]) / d dphi: the quaternion product q * [v', 0] = [w v' + v x v', -v.v'].
  const double w = x[6];
  const Eigen::Vector3d v(x[3], x[4], x[5]);
  Eigen::Matrix<double, 7, 6> P = Eigen::Matrix<double, 7, 6>::Zero();
  P.block<3, 3>(0, 0).setIdentity();
  P.block<3, 3>(3, 3) = 0.5 * (w * Eigen::Matrix3d::Identity() + core::Hat(v));
  P.block<1, 3>(6, 3) = -0.5 * v.transpose();
  return P;
}

Eigen::Matrix<double, 6, 7> PosePlusJacobianPseudoInverse(const double* x) {
  // (P^T P)^-1 P^T with P^T P = diag(I, I / 4) for a unit quaternion.
  Eigen::Matrix<double, 6, 7> P_pinv = PosePlusJacobian(x).transpose();
  P_pinv.bottomRows<3>() *= 4.0;
  return P_pinv;
}

bool PoseManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>>{jacobian} = PosePlusJacobian(x);
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::Map<const Eigen::Quaterniond> qx(x + 3);
  Eigen::Map<const Eigen::Quaterniond> qy(y + 3);
  Eigen::Map<Eigen::Vector3d>{y_minus_x} =
      Eigen::Map<const Eigen::Vector3d>(y) - Eigen::Map<const Eigen::Vector3d>(x);
  Eigen::Map<Eigen::Vector3d>{y_minus_x + 3} = core::LogSO3(qx.conjugate() * qy);
  return true;
}

bool PoseManifold::MinusJacobian(const double* x, double* jacobian) const {
  // d Log(q^-1 y) / d y at y = q is the left inverse of the Plus Jacobian: P^+.
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>>{jacobian} =
      PosePlusJacobianPseudoInverse(x);
  return true;
}

}  // namespace longmap::vio
