#pragma once

// The VIO state covariance on its way to rt/longmap/odom: packed into the fixed-size odometry
// message (topics.h), and converted from the estimator's tangent convention to nav_msgs/Odometry's.
//
// The estimator's (vio::VioResult::covariance, state_covariance.h): 9x9 over [dp, dphi, dv] with
//   p' = p + dp (M),  R' = R Exp(dphi) (body),  v' = v + dv (M),   R = R_M_I.
// nav_msgs/Odometry's: pose.covariance 6x6 row-major over (x, y, z, rotX, rotY, rotZ) of the
// pose in the parent frame (odom = M); twist.covariance over (vx, vy, vz, wx, wy, wz) in the
// child frame (body I). To first order:
//   position:  dx = dp                                   (already a parent-frame offset)
//   rotation:  R Exp(dphi) = Exp(R dphi) R,  so dtheta = R dphi   (the adjoint of SO(3))
//   velocity:  v_I = R^T v_M,  v_I' = Exp(-dphi) R^T (v + dv) ~ v_I + Hat(v_I) dphi + R^T dv
// i.e. [dx; dtheta; dv_I] = J [dp; dphi; dv] with J below, and Sigma_ros = J Sigma J^T. No
// translation-rotation coupling appears (as it would for an SE(3) perturbation T Exp(xi)) because
// the estimator perturbs the position additively in M.
//
// The angular rate is not estimated (the odometry publishes 0 rad/s), so its variances are -1:
// the marker ROS uses for a quantity that is not provided (sensor_msgs/Imu's covariance[0]);
// a filter must not fuse it. A value from the gyro noise density would describe a measurement
// the message does not carry.

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/vio/imu_preintegration.h"

namespace longmap::daemon {

inline constexpr int kPackedCovarianceSize = 45;  // upper triangle of a symmetric 9x9
inline constexpr double kUnknownVariance = -1.0;  // ROS: "not provided"

// Row-major upper triangle: P(0,0), P(0,1), ..., P(0,8), P(1,1), ..., P(8,8).
void PackCovariance(const vio::Matrix9d& P, double* packed);
vio::Matrix9d UnpackCovariance(const double* packed);

// d [x, theta (parent frame), v_I] / d [dp, dphi, dv] at the state (T_M_I, v_M).
vio::Matrix9d RosFromEstimatorJacobian(const core::SE3& T_M_I, const Eigen::Vector3d& v_M);

struct RosOdometryCovariance {
  core::Matrix6d pose;   // (x, y, z, rotX, rotY, rotZ), parent frame
  core::Matrix6d twist;  // (vx, vy, vz, wx, wy, wz), body frame; angular block unknown (-1)
};
RosOdometryCovariance ToRosOdometryCovariance(const vio::Matrix9d& P, const core::SE3& T_M_I,
                                              const Eigen::Vector3d& v_M);

}  // namespace longmap::daemon
