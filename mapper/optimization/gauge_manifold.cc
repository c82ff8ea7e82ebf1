#include "mapper/optimization/gauge_manifold.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace longmap::optimization {
namespace {

// Elementary rotations as quaternions and their derivatives with respect to the angle: for
// q(a) = [cos(a/2), sin(a/2) axis], dq/da = 1/2 [-sin(a/2), cos(a/2) axis]. Eigen's quaternion
// product is the plain Hamilton product, so it differentiates a product factor by factor.
Eigen::Quaterniond AxisQuaternion(double angle, int axis, bool derivative) {
  const double c = std::cos(0.5 * angle), s = std::sin(0.5 * angle);
  Eigen::Quaterniond q(derivative ? -0.5 * s : c, 0.0, 0.0, 0.0);
  q.coeffs()[axis] = derivative ? 0.5 * c : s;
  return q;
}

struct Decomposition {
  Eigen::Vector3d t;
  Eigen::Vector3d rpy;
  double sign;  // +-1: the rebuilt quaternion's sign that matches the input's
};

Decomposition Decompose(const double* x) {
  const Eigen::Quaterniond q = Eigen::Map<const Eigen::Quaterniond>(x + 3).normalized();
  Decomposition d{Eigen::Vector3d(x[0], x[1], x[2]), RollPitchYaw(q.toRotationMatrix()), 1.0};
  const Eigen::Quaterniond rebuilt = AxisQuaternion(d.rpy.z(), 2, false) *
                                     AxisQuaternion(d.rpy.y(), 1, false) *
                                     AxisQuaternion(d.rpy.x(), 0, false);
  d.sign = rebuilt.coeffs().dot(q.coeffs()) < 0.0 ? -1.0 : 1.0;
  return d;
}

}  // namespace

Eigen::Vector3d RollPitchYaw(const Eigen::Matrix3d& R) {
  // R = Rz Ry Rx: R(2,0) = -sin(pitch), R(2,1) = cos(pitch) sin(roll), R(2,2) = cos(pitch)
  // cos(roll).
  return {std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
          std::atan2(R(1, 0), R(0, 0))};
}

bool PositionYawFixedManifold::Plus(const double* x, const double* delta,
                                    double* x_plus_delta) const {
  const Decomposition d = Decompose(x);
  const Eigen::Quaterniond q = AxisQuaternion(d.rpy.z(), 2, false) *
                               AxisQuaternion(d.rpy.y() + delta[1], 1, false) *
                               AxisQuaternion(d.rpy.x() + delta[0], 0, false);
  Eigen::Map<Eigen::Vector3d>{x_plus_delta} = d.t;
  Eigen::Map<Eigen::Vector4d>{x_plus_delta + 3} = d.sign * q.coeffs();
  return true;
}

bool PositionYawFixedManifold::PlusJacobian(const double* x, double* jacobian) const {
  const Decomposition d = Decompose(x);
  const Eigen::Quaterniond qz = AxisQuaternion(d.rpy.z(), 2, false);
  const Eigen::Quaterniond d_roll =
      qz * AxisQuaternion(d.rpy.y(), 1, false) * AxisQuaternion(d.rpy.x(), 0, true);
  const Eigen::Quaterniond d_pitch =
      qz * AxisQuaternion(d.rpy.y(), 1, true) * AxisQuaternion(d.rpy.x(), 0, false);
  Eigen::Map<Eigen::Matrix<double, 7, 2, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.block<4, 1>(3, 0) = d.sign * d_roll.coeffs();
  J.block<4, 1>(3, 1) = d.sign * d_pitch.coeffs();
  return true;
}

bool PositionYawFixedManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Decomposition dy = Decompose(y), dx = Decompose(x);
  y_minus_x[0] = dy.rpy.x() - dx.rpy.x();
  y_minus_x[1] = dy.rpy.y() - dx.rpy.y();
  return true;
}

bool PositionYawFixedManifold::MinusJacobian(const double* x, double* jacobian) const {
  // The left inverse of the Plus Jacobian P: (P^T P)^-1 P^T.
  Eigen::Matrix<double, 7, 2, Eigen::RowMajor> P;
  PlusJacobian(x, P.data());
  const Eigen::Matrix<double, 2, 7> P_pinv = (P.transpose() * P).inverse() * P.transpose();
  Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>>{jacobian} = P_pinv;
  return true;
}

}  // namespace longmap::optimization
