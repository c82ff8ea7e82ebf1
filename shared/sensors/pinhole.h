#pragma once

// The pinhole part every camera model shares (pinhole-radtan, pinhole-equidistant, fov): the
// affine map between the distorted normalized image plane md and pixels,
//   u = fx mdx + cx,  v = fy mdy + cy,        md = ((u - cx) / fx, (v - cy) / fy),
// with d uv / d md = diag(fx, fy) and d uv / d [fx fy cx cy] = [mdx 0 1 0; 0 mdy 0 1];
// and the perspective division of the models that divide by z (pinhole-radtan, fov),
//   m = (x / z, y / z),  d m / d p = [1/z, 0, -x/z^2; 0, 1/z, -y/z^2] = [1/z, 0, -mx/z; 0, 1/z,
//   -my/z].

#include <span>

#include <Eigen/Core>

#include "shared/sensors/projection_limits.h"

namespace longmap::sensors {

struct PinholeIntrinsics {
  static constexpr int kNumParams = 4;

  // The first four of a model's params: fx fy cx cy (px).
  explicit PinholeIntrinsics(std::span<const double> params)
      : fx(params[0]), fy(params[1]), cx(params[2]), cy(params[3]) {}

  Eigen::Vector2d ToPixel(const Eigen::Vector2d& md) const {
    return {fx * md.x() + cx, fy * md.y() + cy};
  }
  Eigen::Vector2d ToNormalized(const Eigen::Vector2d& uv) const {
    return {(uv.x() - cx) / fx, (uv.y() - cy) / fy};
  }
  // diag(fx, fy) * J_md: a Jacobian of md carried to pixels.
  Eigen::Matrix<double, 2, 3> ToPixelJacobian(const Eigen::Matrix<double, 2, 3>& J_md) const {
    Eigen::Matrix<double, 2, 3> J;
    J.row(0) = fx * J_md.row(0);
    J.row(1) = fy * J_md.row(1);
    return J;
  }
  // d uv / d [fx fy cx cy] at md.
  static Eigen::Matrix<double, 2, 4> ParamsJacobian(const Eigen::Vector2d& md) {
    Eigen::Matrix<double, 2, 4> J;
    J << md.x(), 0.0, 1.0, 0.0,  //
        0.0, md.y(), 0.0, 1.0;
    return J;
  }

  double fx, fy, cx, cy;
};

// m = (x / z, y / z) and 1 / z, when z > kMinProjectionDepth; false (outputs untouched) otherwise.
inline bool PerspectiveDivide(const Eigen::Vector3d& p_C, Eigen::Vector2d* m, double* inv_z) {
  const double z = p_C.z();
  if (!(z > kMinProjectionDepth)) return false;
  *inv_z = 1.0 / z;
  *m = Eigen::Vector2d(p_C.x() * *inv_z, p_C.y() * *inv_z);
  return true;
}

// d m / d p of PerspectiveDivide, from its outputs.
inline Eigen::Matrix<double, 2, 3> PerspectiveJacobian(const Eigen::Vector2d& m, double inv_z) {
  Eigen::Matrix<double, 2, 3> J;
  J << inv_z, 0.0, -m.x() * inv_z,  //
      0.0, inv_z, -m.y() * inv_z;
  return J;
}

}  // namespace longmap::sensors
