#include "shared/core/se3.h"

#include <cmath>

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

namespace {

// Barfoot's Q(rho, phi) of se3.h's Jl_SE3.
Eigen::Matrix3d QMatrix(const Eigen::Vector3d& rho, const Eigen::Vector3d& phi) {
  const Eigen::Matrix3d P = Hat(rho);
  const Eigen::Matrix3d F = Hat(phi);
  const double t = phi.norm();
  double a = 1.0 / 6.0, b = 1.0 / 24.0, c = 1.0 / 120.0;
  // The closed forms cancel catastrophically below ~1e-2 rad (b and c divide by t^4, t^5), so
  // the Taylor series (next terms O(t^2) relative) takes over earlier than kSmallAngleRad.
  if (t > 1e-2) {
    const double t2 = t * t, s = std::sin(t), co = std::cos(t);
    a = (t - s) / (t2 * t);
    b = (t2 + 2.0 * co - 2.0) / (2.0 * t2 * t2);
    c = (2.0 * t - 3.0 * s + t * co) / (2.0 * t2 * t2 * t);
  } else {
    const double t2 = t * t;
    a = 1.0 / 6.0 - t2 / 120.0;
    b = 1.0 / 24.0 - t2 / 720.0;
    c = 1.0 / 120.0 - t2 / 2520.0;
  }
  const Eigen::Matrix3d FP = F * P, PF = P * F, FPF = FP * F;
  return 0.5 * P + a * (FP + PF + FPF) + b * (F * FP + PF * F - 3.0 * FPF) +
         c * (FPF * F + F * FPF);
}

}  // namespace

Matrix6d LeftJacobianInverseSE3(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>(), phi = xi.tail<3>();
  const Eigen::Matrix3d Jl_inv = LeftJacobianInverseSO3(phi);
  Matrix6d J = Matrix6d::Zero();
  J.topLeftCorner<3, 3>() = Jl_inv;
  J.bottomRightCorner<3, 3>() = Jl_inv;
  J.topRightCorner<3, 3>() = -Jl_inv * QMatrix(rho, phi) * Jl_inv;
  return J;
}

Matrix6d RightJacobianInverseSE3(const Vector6d& xi) { return LeftJacobianInverseSE3(-xi); }

SE3 Interpolate(const SE3& a, const SE3& b, double alpha) {
  return {a.q().slerp(alpha, b.q()), (1.0 - alpha) * a.t() + alpha * b.t()};
}

double RotationDistance(const SE3& a, const SE3& b) { return AngularDistance(a.q(), b.q()); }

double TranslationDistance(const SE3& a, const SE3& b) { return (a.t() - b.t()).norm(); }

}  // namespace longmap::core
