#pragma once

// BAL's camera model, templated on the scalar so that Ceres can differentiate it automatically:
//   P = R(r) X + t          (r a Rodrigues vector, ceres::AngleAxisRotatePoint)
//   p = -P / P.z            (the camera looks down -z)
//   r(p) = 1 + k1 |p|^2 + k2 |p|^4
//   pixel = f r(p) p
// camera = [r (3), t (3), f, k1, k2].

#include <ceres/rotation.h>

namespace longmap::bal {

template <typename T>
void BalProject(const T* camera, const T* point, T* pixel) {
  T P[3];
  ceres::AngleAxisRotatePoint(camera, point, P);
  P[0] += camera[3];
  P[1] += camera[4];
  P[2] += camera[5];
  const T px = -P[0] / P[2];
  const T py = -P[1] / P[2];
  const T r2 = px * px + py * py;
  const T distortion = T(1.0) + r2 * (camera[7] + camera[8] * r2);
  pixel[0] = camera[6] * distortion * px;
  pixel[1] = camera[6] * distortion * py;
}

}  // namespace longmap::bal
