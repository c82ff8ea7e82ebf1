#include "shared/core/so3.h"

#include <cmath>

#include <Eigen/SVD>

namespace longmap::core {
namespace {
// The Jacobians' closed forms cancel catastrophically (1 - cos theta) well before kSmallAngleRad;
// below this angle their Taylor series to theta^2 are exact to double precision.
constexpr double kJacobianSeriesAngleRad = 1e-3;
}  // namespace

Eigen::Matrix3d Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& m) { return {m(2, 1), m(0, 2), m(1, 0)}; }

Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& phi) {
  const double theta_sq = phi.squaredNorm();
  const double theta = std::sqrt(theta_sq);
  double w = 0.0;
  double k = 0.0;  // sin(theta / 2) / theta
  if (theta < kSmallAngleRad) {
    w = 1.0 - theta_sq / 8.0;
    k = 0.5 - theta_sq / 48.0;
  } else {
    w = std::cos(0.5 * theta);
    k = std::sin(0.5 * theta) / theta;
  }
  Eigen::Quaterniond q(w, k * phi.x(), k * phi.y(), k * phi.z());
  q.normalize();
  return q;
}

Eigen::Vector3d LogSO3(const Eigen::Quaterniond& q_in) {
  const Eigen::Quaterniond q = CanonicalQuaternion(q_in);
  const Eigen::Vector3d v = q.vec();
  const double n = v.norm();  // sin(theta / 2)
  const double w = q.w();     // cos(theta / 2) >= 0
  if (n < kSmallAngleRad) {
    // theta = 2 atan(n / w) ~= 2 n / w (1 - n^2 / (3 w^2)); w ~= 1 here.
    return (2.0 / w) * (1.0 - n * n / (3.0 * w * w)) * v;
  }
  // atan2 stays well conditioned up to theta = pi, where w -> 0.
  const double theta = 2.0 * std::atan2(n, w);
  return (theta / n) * v;
}

Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& phi) {
  const double theta_sq = phi.squaredNorm();
  const Eigen::Matrix3d Phi = Hat(phi);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  if (theta_sq < kJacobianSeriesAngleRad * kJacobianSeriesAngleRad) {
    return I - (0.5 - theta_sq / 24.0) * Phi + (1.0 / 6.0 - theta_sq / 120.0) * Phi * Phi;
  }
  const double theta = std::sqrt(theta_sq);
  return I - (1.0 - std::cos(theta)) / theta_sq * Phi +
         (theta - std::sin(theta)) / (theta_sq * theta) * Phi * Phi;
}

Eigen::Matrix3d RightJacobianInverseSO3(const Eigen::Vector3d& phi) {
  const double theta_sq = phi.squaredNorm();
  const Eigen::Matrix3d Phi = Hat(phi);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  if (theta_sq < kJacobianSeriesAngleRad * kJacobianSeriesAngleRad) {
    return I + 0.5 * Phi + (1.0 / 12.0 + theta_sq / 720.0) * Phi * Phi;
  }
  const double theta = std::sqrt(theta_sq);
  // (1 + cos theta) / sin theta written as cot(theta / 2): both vanish at theta = pi, their ratio
  // does not, and the half-angle form keeps it accurate there.
  const double half = 0.5 * theta;
  return I + 0.5 * Phi +
         (1.0 / theta_sq - std::cos(half) / (2.0 * theta * std::sin(half))) * Phi * Phi;
}

Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& phi) { return RightJacobianSO3(-phi); }

Eigen::Matrix3d LeftJacobianInverseSO3(const Eigen::Vector3d& phi) {
  return RightJacobianInverseSO3(-phi);
}

Eigen::Quaterniond CanonicalQuaternion(const Eigen::Quaterniond& q) {
  Eigen::Quaterniond out = q.normalized();
  if (out.w() < 0.0) out.coeffs() = -out.coeffs();
  return out;
}

double AngularDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return LogSO3(a.conjugate() * b).norm();
}

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

double YawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

Eigen::Matrix3d RotationZ(double yaw_rad) {
  return Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace longmap::core
