#include "shared/sensors/pinhole_equidistant.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "shared/core/check.h"

namespace longmap::sensors {
namespace {

// Below this angle from the axis the on-axis limits replace theta / rho and d s / d rho.
constexpr double kSmallTheta = 1e-8;
// The fold angle is bracketed on a grid of this many steps over (0, pi], then bisected.
constexpr int kFoldSearchSteps = 4096;
constexpr int kMaxUnprojectIterations = 100;
// |theta_d(theta) - r_d| at convergence (rad; 2e-12 px at f = 190 px).
constexpr double kUnprojectTolerance = 1e-14;
// What Unproject accepts after iterating (1e-10 px at f = 1000 px).
constexpr double kUnprojectAcceptance = 1e-13;

}  // namespace

PinholeEquidistantModel::PinholeEquidistantModel(std::span<const double> params)
    : pinhole_(params) {
  LONGMAP_CHECK(params.size() == kNumParams, "pinhole-equidistant needs 8 parameters");
  k1_ = params[4];
  k2_ = params[5];
  k3_ = params[6];
  k4_ = params[7];

  // theta_d' is a polynomial in theta^2 that is 1 at 0: its first zero, if any, is where the
  // grid changes sign; bisection then pins it to machine precision.
  max_theta_ = std::numbers::pi;
  const double step = std::numbers::pi / kFoldSearchSteps;
  for (int i = 1; i <= kFoldSearchSteps; ++i) {
    const double theta = i * step;
    if (ThetaDDerivative(theta) <= 0.0) {
      double lo = theta - step;
      double hi = theta;
      for (int b = 0; b < 100 && hi - lo > 1e-15; ++b) {
        const double mid = 0.5 * (lo + hi);
        (ThetaDDerivative(mid) > 0.0 ? lo : hi) = mid;
      }
      max_theta_ = lo;
      break;
    }
  }
  max_theta_d_ = ThetaD(max_theta_);
}

double PinholeEquidistantModel::ThetaD(double theta) const {
  const double t2 = theta * theta;
  return theta * (1.0 + t2 * (k1_ + t2 * (k2_ + t2 * (k3_ + t2 * k4_))));
}

double PinholeEquidistantModel::ThetaDDerivative(double theta) const {
  const double t2 = theta * theta;
  return 1.0 + t2 * (3.0 * k1_ + t2 * (5.0 * k2_ + t2 * (7.0 * k3_ + t2 * 9.0 * k4_)));
}

bool PinholeEquidistantModel::Project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
                                      Eigen::Matrix<double, 2, 3>* J_point,
                                      Eigen::Matrix<double, 2, Eigen::Dynamic>* J_params) const {
  const double x = p_C.x();
  const double y = p_C.y();
  const double z = p_C.z();
  const double rho2 = x * x + y * y;
  const double R2 = rho2 + z * z;
  if (!(R2 > kMinEquidistantNorm * kMinEquidistantNorm)) return false;
  const double rho = std::sqrt(rho2);
  const double theta = std::atan2(rho, z);
  if (!(theta < max_theta_)) return false;

  const double t2 = theta * theta;
  const double poly = 1.0 + t2 * (k1_ + t2 * (k2_ + t2 * (k3_ + t2 * k4_)));
  const bool on_axis = theta < kSmallTheta;  // implies z > 0
  const double theta_over_rho = on_axis ? 1.0 / z : theta / rho;
  const double s = theta_over_rho * poly;
  const Eigen::Vector2d md(s * x, s * y);
  *uv = pinhole_.ToPixel(md);
  if (!uv->allFinite()) return false;

  const double fx = pinhole_.fx;
  const double fy = pinhole_.fy;
  if (J_point != nullptr) {
    const double theta_d_prime = ThetaDDerivative(theta);
    const double c =
        on_axis ? 2.0 * (k1_ - 1.0 / 3.0) / (z * z * z) : (theta_d_prime * z / R2 - s) / rho2;
    const double ds_dz = -theta_d_prime / R2;
    *J_point << fx * (s + c * x * x), fx * c * x * y, fx * x * ds_dz,  //
        fy * c * x * y, fy * (s + c * y * y), fy * y * ds_dz;
  }
  if (J_params != nullptr) {
    const double ax = theta_over_rho * x;  // (theta / rho) x, the k-free part of mdx
    const double ay = theta_over_rho * y;
    const double t4 = t2 * t2;
    const double t6 = t4 * t2;
    const double t8 = t4 * t4;
    J_params->resize(2, kNumParams);
    J_params->leftCols<PinholeIntrinsics::kNumParams>() = PinholeIntrinsics::ParamsJacobian(md);
    J_params->rightCols<4>() << fx * ax * t2, fx * ax * t4, fx * ax * t6, fx * ax * t8,  //
        fy * ay * t2, fy * ay * t4, fy * ay * t6, fy * ay * t8;
  }
  return true;
}

bool PinholeEquidistantModel::Unproject(const Eigen::Vector2d& uv,
                                        Eigen::Vector3d* bearing_C) const {
  const Eigen::Vector2d md = pinhole_.ToNormalized(uv);
  const double r_d = md.norm();
  if (!std::isfinite(r_d) || !(r_d < max_theta_d_)) return false;
  if (r_d == 0.0) {
    *bearing_C = Eigen::Vector3d::UnitZ();
    return true;
  }

  // theta_d(lo) <= r_d <= theta_d(hi) holds throughout; a Newton step leaving the bracket is
  // replaced by bisection, so this always converges.
  double lo = 0.0;
  double hi = max_theta_;
  double theta = std::min(r_d, 0.5 * (lo + hi));
  for (int it = 0; it < kMaxUnprojectIterations; ++it) {
    const double f = ThetaD(theta) - r_d;
    if (std::abs(f) <= kUnprojectTolerance) break;
    (f > 0.0 ? hi : lo) = theta;
    double next = theta - f / ThetaDDerivative(theta);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next == theta) break;
    theta = next;
  }
  if (!(std::abs(ThetaD(theta) - r_d) <= kUnprojectAcceptance)) return false;
  const double scale = std::sin(theta) / r_d;
  *bearing_C = Eigen::Vector3d(scale * md.x(), scale * md.y(), std::cos(theta));
  return true;
}

}  // namespace longmap::sensors
