#include "shared/sensors/fov.h"

#include <cmath>
#include <numbers>

#include "shared/core/check.h"

namespace longmap::sensors {
namespace {

// Below these the series replace expressions that cancel (see fov.h).
constexpr double kSmallS = 1e-3;
constexpr double kSmallW = 1e-2;
constexpr double kSmallT = 1e-4;

// g(s) = atan(s) / s.
double AtanOverS(double s) {
  if (s < kSmallS) {
    const double s2 = s * s;
    return 1.0 + s2 * (-1.0 / 3.0 + s2 * (1.0 / 5.0 - s2 / 7.0));
  }
  return std::atan(s) / s;
}

// h(s) = g'(s) / s = (1 / (1 + s^2) - g(s)) / s^2.
double AtanOverSDerivativeOverS(double s, double g) {
  const double s2 = s * s;
  if (s < kSmallS) return -2.0 / 3.0 + s2 * (4.0 / 5.0 + s2 * (-6.0 / 7.0 + s2 * 8.0 / 9.0));
  return (1.0 / (1.0 + s2) - g) / s2;
}

}  // namespace

FovModel::FovModel(std::span<const double> params) : pinhole_(params) {
  LONGMAP_CHECK(params.size() == kNumParams, "fov needs 5 parameters");
  w_ = params[4];
  a_ = 2.0 * std::tan(0.5 * w_);
  a_over_w_ = a_ / w_;  // exact down to subnormal w: tan(w/2) rounds to w/2 there
}

bool FovModel::Project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
                       Eigen::Matrix<double, 2, 3>* J_point,
                       Eigen::Matrix<double, 2, Eigen::Dynamic>* J_params) const {
  Eigen::Vector2d m;
  double inv_z = 0.0;
  if (!PerspectiveDivide(p_C, &m, &inv_z)) return false;
  const double r2 = m.squaredNorm();
  const double s = a_ * std::sqrt(r2);
  const double g = AtanOverS(s);
  const double f = a_over_w_ * g;
  const Eigen::Vector2d md = f * m;
  *uv = pinhole_.ToPixel(md);
  if (!uv->allFinite()) return false;

  if (J_point == nullptr && J_params == nullptr) return true;
  const double h = AtanOverSDerivativeOverS(s, g);
  if (J_point != nullptr) {
    const Eigen::Matrix2d J_md_m =
        f * Eigen::Matrix2d::Identity() + a_over_w_ * a_ * a_ * h * m * m.transpose();
    *J_point = pinhole_.ToPixelJacobian(J_md_m * PerspectiveJacobian(m, inv_z));
  }
  if (J_params != nullptr) {
    const double a_prime = 1.0 + 0.25 * a_ * a_;
    double d_a_over_w;
    if (w_ < kSmallW) {
      const double w2 = w_ * w_;
      d_a_over_w = w_ * (1.0 / 6.0 + w2 * (1.0 / 30.0 + w2 * 17.0 / 3360.0));
    } else {
      d_a_over_w = (w_ * a_prime - a_) / (w_ * w_);
    }
    const double df_dw = d_a_over_w * g + a_over_w_ * h * a_ * r2 * a_prime;
    J_params->resize(2, kNumParams);
    J_params->leftCols<PinholeIntrinsics::kNumParams>() = PinholeIntrinsics::ParamsJacobian(md);
    J_params->col(4) << pinhole_.fx * m.x() * df_dw, pinhole_.fy * m.y() * df_dw;
  }
  return true;
}

bool FovModel::Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing_C) const {
  const Eigen::Vector2d md = pinhole_.ToNormalized(uv);
  const double r_d = md.norm();
  const double t = w_ * r_d;
  if (!std::isfinite(t) || !(t < 0.5 * std::numbers::pi)) return false;
  // r / r_d = (tan(t) / t) (w / a), with tan(t) / t = 1 + t^2/3 + 2 t^4 / 15 + ... on the axis.
  const double tan_t_over_t =
      t < kSmallT ? 1.0 + t * t * (1.0 / 3.0 + t * t * 2.0 / 15.0) : std::tan(t) / t;
  const Eigen::Vector2d m = (tan_t_over_t / a_over_w_) * md;
  *bearing_C = Eigen::Vector3d(m.x(), m.y(), 1.0).normalized();
  return bearing_C->z() > kMinProjectionDepth;
}

}  // namespace longmap::sensors
