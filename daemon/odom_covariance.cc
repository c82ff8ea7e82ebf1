#include "daemon/odom_covariance.h"

#include "shared/core/so3.h"

namespace longmap::daemon {

void PackCovariance(const vio::Matrix9d& P, double* packed) {
  int k = 0;
  for (int r = 0; r < 9; ++r) {
    for (int c = r; c < 9; ++c) packed[k++] = P(r, c);
  }
}

vio::Matrix9d UnpackCovariance(const double* packed) {
  vio::Matrix9d P;
  int k = 0;
  for (int r = 0; r < 9; ++r) {
    for (int c = r; c < 9; ++c) {
      P(r, c) = packed[k];
      P(c, r) = packed[k];
      ++k;
    }
  }
  return P;
}

vio::Matrix9d RosFromEstimatorJacobian(const core::SE3& T_M_I, const Eigen::Vector3d& v_M) {
  const Eigen::Matrix3d R = T_M_I.R();
  const Eigen::Vector3d v_I = R.transpose() * v_M;
  vio::Matrix9d J = vio::Matrix9d::Zero();
  J.block<3, 3>(0, 0).setIdentity();     // dx = dp
  J.block<3, 3>(3, 3) = R;               // dtheta = R dphi
  J.block<3, 3>(6, 3) = core::Hat(v_I);  // dv_I = Hat(v_I) dphi + R^T dv
  J.block<3, 3>(6, 6) = R.transpose();
  return J;
}

RosOdometryCovariance ToRosOdometryCovariance(const vio::Matrix9d& P, const core::SE3& T_M_I,
                                              const Eigen::Vector3d& v_M) {
  const vio::Matrix9d J = RosFromEstimatorJacobian(T_M_I, v_M);
  vio::Matrix9d S = J * P * J.transpose();
  S = 0.5 * (S + S.transpose());
  RosOdometryCovariance out;
  out.pose = S.topLeftCorner<6, 6>();
  out.twist = core::Matrix6d::Zero();
  out.twist.topLeftCorner<3, 3>() = S.bottomRightCorner<3, 3>();
  out.twist.diagonal().tail<3>().setConstant(kUnknownVariance);
  return out;
}

}  // namespace longmap::daemon
