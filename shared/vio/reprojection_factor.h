#pragma once

// Reprojection of a landmark parametrized by its inverse distance rho along a fixed unit bearing
// f in the camera Ca of its anchor keyframe a, observed as pixel z in camera Ct of frame t:
//   p_Ia = R_I_Ca f / rho + t_I_Ca,  p_M = T_M_Ia p_Ia,  p_Ct = T_I_Ct^-1 T_M_It^-1 p_M
//   e    = (pi(p_Ct) - z) / sigma_px
// Projection is invariant to a positive scale, so we project h = rho p_Ct instead,
//   h = R_Ct_I (R_M_It^T (R_M_Ia (R_I_Ca f + rho t_I_Ca) + rho (t_M_Ia - t_M_It)) - rho t_I_Ct),
// which stays finite for points at infinity (rho -> 0).
//
// Why inverse distance in an anchor (VINS-Fusion) rather than a 3-D point in M (OKVIS): one
// parameter per landmark instead of three, so the Schur elimination that Ceres does per landmark
// is a scalar; the error is close to Gaussian in rho for distant, low-parallax points (Civera et
// al. 2008), where a 3-D point's depth uncertainty is long-tailed; a stereo pair of the anchor
// frame constrains rho alone, without touching any pose. The price: the anchor bearing is taken
// as exact, and a landmark must leave the window with its anchor (marginalization.md).
//
// Jacobians with respect to the right-perturbed poses ([dp, dphi], pose_manifold.h) and rho:
//   d h / d dp_a   =  rho R_Ct_I R_M_It^T          d h / d dphi_a = -R_Ct_I R_M_It^T R_M_Ia
//   Hat(q_a) d h / d dp_t   = -rho R_Ct_I R_M_It^T          d h / d dphi_t =  R_Ct_I Hat(u) d h / d
//   rho    =  R_Ct_I (R_M_It^T (R_M_Ia t_I_Ca + t_M_Ia - t_M_It) - t_I_Ct)
// with q_a = R_I_Ca f + rho t_I_Ca and u = R_M_It^T (R_M_Ia q_a + rho (t_M_Ia - t_M_It)).

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/sensors/camera.h"

namespace longmap::vio {

// The fixed part of one observation: the cameras' extrinsics and model, the anchor bearing, the
// observed pixel and its standard deviation. `camera` must outlive the factor.
struct AnchoredObservation {
  const sensors::Camera* camera = nullptr;                // the observing camera Ct
  core::SE3 T_I_Ca;                                       // anchor camera extrinsics
  core::SE3 T_I_Ct;                                       // observing camera extrinsics
  Eigen::Vector3d bearing_Ca = Eigen::Vector3d::UnitZ();  // unit anchor bearing f
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();        // observed pixel z
  double sigma_px = 1.0;
};

struct ReprojectionJacobians {
  Eigen::Matrix<double, 2, 6> anchor_pose;
  Eigen::Matrix<double, 2, 6> target_pose;
  Eigen::Vector2d inverse_distance;
};

// The whitened residual e (2) and, if asked for, its tangent Jacobians. False when the point is
// behind the observing camera or outside the model's domain.
bool AnchoredReprojectionResidual(const AnchoredObservation& obs, const core::SE3& T_M_Ia,
                                  const core::SE3& T_M_It, double rho, Eigen::Vector2d* residual,
                                  ReprojectionJacobians* jacobians = nullptr);

// Observed from another frame: blocks [anchor pose (7), target pose (7), rho (1)].
class ReprojectionFactor final : public ceres::SizedCostFunction<2, 7, 7, 1> {
 public:
  explicit ReprojectionFactor(const AnchoredObservation& obs) : obs_(obs) {}
  // Re-targets the factor to another observation: the window optimizer reuses its factors
  // across solves instead of allocating thousands per solve.
  void Reset(const AnchoredObservation& obs) { obs_ = obs; }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  AnchoredObservation obs_;
};

// Observed from another camera of the anchor frame itself (stereo): the pose cancels, h depends
// on rho alone. Block [rho (1)].
class SameFrameReprojectionFactor final : public ceres::SizedCostFunction<2, 1> {
 public:
  explicit SameFrameReprojectionFactor(const AnchoredObservation& obs) : obs_(obs) {}
  void Reset(const AnchoredObservation& obs) { obs_ = obs; }  // as ReprojectionFactor::Reset
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  AnchoredObservation obs_;
};

}  // namespace longmap::vio
