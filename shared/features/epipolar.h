#pragma once

// Epipolar geometry on unit bearing vectors, so that it holds for any camera model (fisheye
// included): no normalized image plane, no z > 0 assumption.
//
// With (R, t) = (R_C1_C0, t_C1_C0), a point X_C0 = d f0 is seen from C1 at X_C1 = d R f0 + t, so
// t, R f0 and the bearing f1 lie in one plane through C1's centre, the epipolar plane, of normal
//   n = t x (R f0).
// The epipolar error of f1 is its angle from that plane: sin(e) = |f1 . n| / |n|. On the baseline
// (R f0 parallel to t) the plane is undefined and f1 must point along R f0 itself: sin(e) =
// |(R f0) x f1|. A threshold in pixels maps to an angle through the focal length: e = px / f
// (exact at the principal point of a pinhole camera, the local scale elsewhere).

#include <Eigen/Core>

namespace longmap::features {

// sin of the angle between f1 and the epipolar plane of (t, Rf0); t need not be unit, but must be
// non-zero.
inline double EpipolarSine(const Eigen::Vector3d& t, const Eigen::Vector3d& Rf0,
                           const Eigen::Vector3d& f1) {
  const Eigen::Vector3d n = t.cross(Rf0);
  const double n_norm = n.norm();
  if (n_norm <= 1e-9 * t.norm()) return Rf0.cross(f1).norm();
  return std::abs(f1.dot(n)) / n_norm;
}

}  // namespace longmap::features
