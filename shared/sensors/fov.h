#pragma once

// Devernay-Faugeras FOV ("field of view", ATAN) fisheye model: Tango and ZR300 fisheye cameras,
// maplab's "fisheye", PTAM's ATAN camera. Parameters [fx fy cx cy w], w the field-of-view
// parameter (rad), valid in (0, pi).
//
// Projection of p_C = (x, y, z), z > 0:
//   m   = (x / z, y / z),  r = |m|
//   a   = 2 tan(w / 2)
//   r_d = atan(a r) / w
//   md  = f m  with  f = r_d / r = (a / w) g(a r),  g(s) = atan(s) / s
//   u   = fx mdx + cx,  v = fy mdy + cy
//
// Jacobians, with s = a r, g'(s) = (1 / (1 + s^2) - g(s)) / s and h(s) = g'(s) / s:
//   d m / d p  = [1/z, 0, -x/z^2; 0, 1/z, -y/z^2]
//   d md / d m = f I + (a^3 / w) h(s) m m^T          (d f / d m = (a/w) g'(s) a m / r)
//   d f / d w  = (a/w)' g(s) + (a / w) h(s) a r^2 a'  with a' = 1 + a^2 / 4 (= sec^2(w/2)),
//                (a/w)' = (w a' - a) / w^2
//   d uv / d [fx fy cx cy] = [mdx 0 1 0; 0 mdy 0 1],   d uv / d w = diag(fx, fy) m d f / d w
//
// Limits. r -> 0: g -> 1, h -> -2/3 (series g = 1 - s^2/3 + s^4/5 - ..., used for s < 1e-3 so
// that the point on the optical axis has exact values and Jacobians). w -> 0: a / w -> 1 and
// the model becomes the undistorted pinhole; (a/w)' cancels catastrophically there and uses its
// series w/6 + w^3/30 + 17 w^5 / 3360 for w < 1e-2.
//
// Valid domain of Project: z > kMinProjectionDepth (r_d then stays below pi / (2 w)).
// Unproject has a closed form, r = tan(w r_d) / a, defined for w r_d < pi / 2: pixels beyond
// that radius lie outside the model's field of view and return false.

#include <span>

#include <Eigen/Core>

#include "shared/sensors/pinhole.h"
#include "shared/sensors/projection_limits.h"

namespace longmap::sensors {

class FovModel {
 public:
  static constexpr int kNumParams = 5;

  // params: fx fy cx cy w (checked by Camera::Create, not here).
  explicit FovModel(std::span<const double> params);

  bool Project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* J_point = nullptr,
               Eigen::Matrix<double, 2, Eigen::Dynamic>* J_params = nullptr) const;
  bool Unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing_C) const;

 private:
  PinholeIntrinsics pinhole_;
  double w_;
  double a_;         // 2 tan(w / 2)
  double a_over_w_;  // a / w
};

}  // namespace longmap::sensors
