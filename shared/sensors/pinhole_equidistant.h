#pragma once

// Pinhole + equidistant (Kannala-Brandt) fisheye distortion: Kalibr "pinhole-equi", OpenCV's
// cv::fisheye, TUM-VI. Parameters [fx fy cx cy k1 k2 k3 k4].
//
// Projection of p_C = (x, y, z), measured from the optical axis with atan2 so that rays beyond
// 90 deg (z <= 0) project too, as wide fisheyes need (TUM-VI's corners are at ~110 deg):
//   rho     = sqrt(x^2 + y^2),  theta = atan2(rho, z)
//   theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
//   md      = s (x, y)  with  s = theta_d / rho        (|md| = theta_d)
//   u       = fx mdx + cx,  v = fy mdy + cy
//
// Jacobians, with R2 = rho^2 + z^2 (d theta / d rho = z / R2, d theta / d z = -rho / R2) and
// theta_d' = d theta_d / d theta = 1 + 3 k1 theta^2 + 5 k2 theta^4 + 7 k3 theta^6 + 9 k4 theta^8:
//   d s / d rho = (theta_d' z / R2 - s) / rho,   d s / d z = -theta_d' / R2
//   d md / d (x, y) = s I + c (x, y) (x, y)^T,   c = (d s / d rho) / rho
//   d md / d z      = (x, y) d s / d z
//   d uv / d [fx fy cx cy] = [mdx 0 1 0; 0 mdy 0 1]
//   d u / d k_i = fx x (theta / rho) theta^(2i),  d v / d k_i = fy y (theta / rho) theta^(2i)
// Near the optical axis (theta < 1e-8) s and c take their limits, theta / rho -> 1 / z and
// c -> 2 (k1 - 1/3) / z^3 (from theta = rho/z - rho^3 / (3 z^3) + ...), which are exact there to
// double precision; the general formulas would divide 0 by 0 on the axis itself.
//
// Valid domain of Project: |p_C| > kMinEquidistantNorm and theta < max_theta(), the first zero of
// theta_d' in (0, pi] (pi when theta_d increases up to pi). Beyond it the image of the lens
// folds back onto itself.
//
// Unproject: |md| = theta_d is solved for theta by Newton's method safeguarded with bisection on
// [0, max_theta()] (theta_d is increasing there, so the root is unique), then
// bearing = (sin(theta) md / |md|, cos(theta)).

#include <span>

#include <Eigen/Core>

#include "shared/sensors/pinhole.h"
#include "shared/sensors/projection_limits.h"

namespace longmap::sensors {

class PinholeEquidistantModel {
 public:
  static constexpr int kNumParams = 8;

  // params: fx fy cx cy k1 k2 k3 k4 (checked by Camera::Create, not here).
  explicit PinholeEquidistantModel(std::span<const double> params);

  bool Project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* J_point = nullptr,
               Eigen::Matrix<double, 2, Eigen::Dynamic>* J_params = nullptr) const;
  bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing_C) const;

  // Largest angle from the optical axis (rad) that projects, and its distorted radius.
  double max_theta() const { return max_theta_; }
  double max_theta_d() const { return max_theta_d_; }

 private:
  double ThetaD(double theta) const;
  double ThetaDDerivative(double theta) const;

  PinholeIntrinsics pinhole_;
  double k1_, k2_, k3_, k4_;
  double max_theta_;
  double max_theta_d_;
};

}  // namespace longmap::sensors
