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

FovModel::FovModel(std::span<const double> params) {
  LONGMAP_CHECK(params.size() == kNumParams, "fov needs 5 parameters");
  fx_ = params[0];
  fy_ = params[1];
  cx_ = params[2];
  cy_ = params[3];
  w_ = params[4];
  a_ = 2.0 * std::tan(0.5 * w_);
  a_over_w_ = a_ / w_;  // exact down to subnormal w: tan(w/2) rounds to w/2 there
}

bool FovModel::Project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
                       Eigen::Matrix<double, 2, 3>* J_point,
                       Eigen::Matrix<double, 2, Eigen::Dynamic>* J_params) const {
  const double z = p_C.z();
  if (!(z > kMinProjectionDepth)) return false;
  const double inv_z = 1.0 / z;
  const Eigen::Vector2d m(p_C.x() * inv_z, p_C.y() * inv_z);
  const double r2 = m.squaredNorm();
  const double s = a_ * std::sqrt(r2);
  const double g = AtanOverS(s);
  const double f = a_over_w_ * g;
  const Eigen::Vector2d md = f * m;
  *uv << fx_ * md.x() + cx_, fy_ * md.y() + cy_;
  if (!uv->allFinite()) return false;

  if (J_point == nullptr && J_params == nullptr) return true;
  const double h = AtanOverSDerivativeOverS(s, g);
  if (J_point != nullptr) {
    const Eigen::Matrix2d J_md_m =
        f * Eigen::Matrix2d::Identity() + a_over_w_ * a_ * a_ * h * m * m.transpose();
    Eigen::Matrix<double, 2, 3> J_m_p;
    J_m_p << inv_z, 0.0, -m.x() * inv_z,  //
        0.0, inv_z, -m.y() * inv_z;
    const Eigen::Matrix<double, 2, 3> J_md_p = J_md_m * J_m_p;
    J_point->row(0) = fx_ * J_md_p.row(0);
    J_point->row(1) = fy_ * J_md_p.row(1);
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
    *J_params << md.x(), 0.0, 1.0, 0.0, fx_ * m.x() * df_dw,  //
        0.0, md.y(), 0.0, 1.0, fy_ * m.y() * df_dw;
  }
  return true;
}

bool FovModel::Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing_C) const {
  const Eigen::Vector2d md((uv.x() - cx_) / fx_, (uv.y() - cy_) / fy_);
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
