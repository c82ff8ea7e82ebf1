#pragma once

// Pinhole + radial-tangential distortion: EuRoC, Kalibr "pinhole-radtan", OpenCV's default model
// (cv::projectPoints with distCoeffs = [k1 k2 p1 p2]). Parameters [fx fy cx cy k1 k2 p1 p2].
//
// Projection of p_C = (x, y, z):
//   m   = (x / z, y / z),  r^2 = mx^2 + my^2
//   rad = 1 + k1 r^2 + k2 r^4
//   xd  = mx rad + 2 p1 mx my + p2 (r^2 + 2 mx^2)
//   yd  = my rad + p1 (r^2 + 2 my^2) + 2 p2 mx my
//   u   = fx xd + cx,  v = fy yd + cy
//
// Jacobians (chain rule d uv / d p = diag(fx, fy) * d md / d m * d m / d p), with
// q = k1 + 2 k2 r^2 (so d rad / d mx = 2 mx q):
//   d m / d p      = [1/z, 0, -x/z^2; 0, 1/z, -y/z^2]
//   d xd / d mx    = rad + 2 mx^2 q + 2 p1 my + 6 p2 mx
//   d xd / d my    = 2 mx my q + 2 p1 mx + 2 p2 my      (= d yd / d mx)
//   d yd / d my    = rad + 2 my^2 q + 6 p1 my + 2 p2 mx
//   d uv / d [fx fy cx cy] = [xd 0 1 0; 0 yd 0 1]
//   d u / d [k1 k2 p1 p2]  = fx [mx r^2, mx r^4, 2 mx my, r^2 + 2 mx^2]
//   d v / d [k1 k2 p1 p2]  = fy [my r^2, my r^4, r^2 + 2 my^2, 2 mx my]
//
// Valid domain of Project: z > kMinProjectionDepth and r^2 < max_r2(), where max_r2() is the
// first root of d(r rad) / dr = 1 + 3 k1 r^2 + 5 k2 r^4 (infinite when there is none, as for
// EuRoC's cam0). Beyond it the radial profile folds back and two rays would share a pixel, so
// the model is meaningless there, not merely inaccurate.
//
// Unproject has no closed form: Newton's method on md(m) = md_observed, with step halving so
// that every step lowers the residual and stays inside r^2 < max_r2(), started from the
// radial-only inverse series; it succeeds when |md(m) - md_observed| < 1e-12 (1e-9 px at
// f = 500 px), and returns false if that is not reached in 50 iterations.

#include <span>

#include <Eigen/Core>

#include "shared/sensors/pinhole.h"
#include "shared/sensors/projection_limits.h"

namespace longmap::sensors {

class PinholeRadtanModel {
 public:
  static constexpr int kNumParams = 8;

  // params: fx fy cx cy k1 k2 p1 p2 (checked by Camera::Create, not here).
  explicit PinholeRadtanModel(std::span<const double> params);

  bool Project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* J_point = nullptr,
               Eigen::Matrix<double, 2, Eigen::Dynamic>* J_params = nullptr) const;
  bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing_C) const;

  // Undistorted radius^2 (normalized image plane) where the radial profile stops increasing;
  // +inf when it increases everywhere.
  double max_r2() const { return max_r2_; }

 private:
  // md(m) and, if asked, d md / d m.
  Eigen::Vector2d Distort(const Eigen::Vector2d& m, Eigen::Matrix2d* J_m) const;

  PinholeIntrinsics pinhole_;
  double k1_, k2_, p1_, p2_;
  double max_r2_;
};

}  // namespace longmap::sensors
