#pragma once

// Rotations on Eigen: the SO(3) exponential and logarithm on unit quaternions, and the left/right
// Jacobians in closed form with their small-angle branches. Conventions (Forster et al. 2017,
// "On-Manifold Preintegration", appendix; Sola et al. 2018, "A micro Lie theory"):
//   Exp(phi + dphi) ~= Exp(phi) * Exp(Jr(phi) * dphi)      (right Jacobian)
//   Exp(phi + dphi) ~= Exp(Jl(phi) * dphi) * Exp(phi)      (left Jacobian), Jl(phi) = Jr(-phi)
//   Log(Exp(phi) * Exp(dphi)) ~= phi + Jr^-1(phi) * dphi
// with theta = |phi| and Phi = Hat(phi):
//   Jr(phi)    = I - (1 - cos theta) / theta^2 Phi + (theta - sin theta) / theta^3 Phi^2
//   Jr^-1(phi) = I + 1/2 Phi + (1 / theta^2 - (1 + cos theta) / (2 theta sin theta)) Phi^2

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace longmap::core {

// Below this angle (rad) the closed forms lose precision and Taylor series take over.
constexpr double kSmallAngleRad = 1e-6;

Eigen::Matrix3d Hat(const Eigen::Vector3d& v);
Eigen::Vector3d Vee(const Eigen::Matrix3d& m);

// Rotation vector (axis * angle, rad) to unit quaternion, and back. Log returns the rotation vector
// of angle in [0, pi]; q and -q give the same result.
Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& phi);
Eigen::Vector3d LogSO3(const Eigen::Quaterniond& q);

Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& phi);
Eigen::Matrix3d RightJacobianInverseSO3(const Eigen::Vector3d& phi);
Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& phi);
Eigen::Matrix3d LeftJacobianInverseSO3(const Eigen::Vector3d& phi);

// Quaternion helpers.
// The representative with w >= 0 (q and -q are the same rotation), normalized.
Eigen::Quaterniond CanonicalQuaternion(const Eigen::Quaterniond& q);
// Angle (rad, in [0, pi]) of the rotation between a and b.
double AngularDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);
// The nearest rotation matrix to m (SVD projection onto SO(3)), for matrices read from files.
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m);
// Yaw (rad) of a rotation about the z axis: the heading of R's x axis projected on the xy plane.
double YawOf(const Eigen::Matrix3d& R);
Eigen::Matrix3d RotationZ(double yaw_rad);

}  // namespace longmap::core
