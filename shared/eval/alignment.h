#pragma once

// Alignment of an estimated trajectory onto the ground truth: the similarity S_G_E = (s, R, t)
// that maps estimate-frame points into the ground-truth frame, p_G = s * R * p_E + t, chosen to
// minimize sum_i |p_G_i - (s R p_E_i + t)|^2 over the associated positions (orientations are not
// used by any method):
//   kSe3   Umeyama (1991) with s = 1: the rigid 6-DoF alignment of the TUM benchmark and evo -a.
//   kSim3  Umeyama with scale: 7 DoF, for monocular estimates (evo -as). `scale` is s, so for an
//          estimate that is the ground truth scaled by 2.5, s = 1/2.5.
//   kYaw   rotation about the gravity axis z plus translation (4 DoF), closed form: for
//          gravity-aligned VIO, whose roll and pitch are observable and must not be absorbed. A
//          tilt of the estimate's frame therefore stays in the error, as it should.
//   kNone  the identity.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/status.h"

namespace longmap::eval {

enum class AlignmentMethod { kNone, kSe3, kSim3, kYaw };

// "none", "se3", "sim3", "yaw".
const char* AlignmentMethodName(AlignmentMethod method);
core::Expected<AlignmentMethod> AlignmentMethodFromName(const std::string& name);

// p_G = scale * (T_G_E.R() * p_E) + T_G_E.t().
struct Sim3Transform {
  double scale = 1.0;
  core::SE3 T_G_E;  // rotation and translation

  Eigen::Vector3d operator*(const Eigen::Vector3d& p_E) const {
    return scale * (T_G_E.q() * p_E) + T_G_E.t();
  }
  // A pose T_E_B of the estimate in the ground-truth frame: rotation R * R_E_B, position S * t_E_B.
  core::SE3 Apply(const core::SE3& T_E_B) const {
    return core::SE3(T_G_E.q() * T_E_B.q(), *this * T_E_B.t());
  }
  // [s R, t; 0 0 0 1].
  Eigen::Matrix4d Matrix() const;
};

// The optimal similarity (with_scale) or rigid transform (without), Umeyama 1991, "Least-squares
// estimation of transformation parameters between two point patterns". Needs at least 3 positions
// that are not collinear (the rotation about a line is undetermined) and, with scale, not all
// equal.
core::Expected<Sim3Transform> AlignUmeyama(const std::vector<Eigen::Vector3d>& p_E,
                                           const std::vector<Eigen::Vector3d>& p_G,
                                           bool with_scale);
// The optimal yaw and translation. Needs horizontal spread (x, y not all equal).
core::Expected<Sim3Transform> AlignYaw(const std::vector<Eigen::Vector3d>& p_E,
                                       const std::vector<Eigen::Vector3d>& p_G);
// Dispatches on `method`; p_E and p_G must have the same size (LONGMAP_CHECK), at least 1.
core::Expected<Sim3Transform> Align(const std::vector<Eigen::Vector3d>& p_E,
                                    const std::vector<Eigen::Vector3d>& p_G,
                                    AlignmentMethod method);

}  // namespace longmap::eval
