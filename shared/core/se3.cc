#include "shared/core/se3.h"

namespace longmap::core {

SE3 SE3::FromMatrix(const Eigen::Matrix4d& T) {
  return {NearestRotation(T.topLeftCorner<3, 3>()), Eigen::Vector3d(T.topRightCorner<3, 1>())};
}

Eigen::Matrix4d SE3::Matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R();
  T.topRightCorner<3, 1>() = t_;
  return T;
}

Eigen::Matrix<double, 3, 4> SE3::Matrix3x4() const {
  Eigen::Matrix<double, 3, 4> T;
  T.leftCols<3>() = R();
  T.col(3) = t_;
  return T;
}

SE3 SE3::Exp(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  return {ExpSO3(phi), LeftJacobianSO3(phi) * rho};
}

Vector6d SE3::Log() const {
  const Eigen::Vector3d phi = LogSO3(q_);
  Vector6d xi;
  xi.head<3>() = LeftJacobianInverseSO3(phi) * t_;
  xi.tail<3>() = phi;
  return xi;
}

Matrix6d SE3::Adjoint() const {
  const Eigen::Matrix3d R = this->R();
  Matrix6d ad = Matrix6d::Zero();
  ad.topLeftCorner<3, 3>() = R;
  ad.topRightCorner<3, 3>() = Hat(t_) * R;
  ad.bottomRightCorner<3, 3>() = R;
  return ad;
}

SE3 Interpolate(const SE3& a, const SE3& b, double alpha) {
  return {a.q().slerp(alpha, b.q()), (1.0 - alpha) * a.t() + alpha * b.t()};
}

double RotationDistance(const SE3& a, const SE3& b) { return AngularDistance(a.q(), b.q()); }

double TranslationDistance(const SE3& a, const SE3& b) { return (a.t() - b.t()).norm(); }

}  // namespace longmap::core
