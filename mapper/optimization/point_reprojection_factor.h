#pragma once

// Reprojection of a landmark stored as a 3D point in its mission frame, the map's own
// parametrization (shared/map/landmark.h), for the full-batch problem. shared/vio's factor keeps an
// inverse distance along a fixed anchor bearing, which suits a sliding window (one parameter, the
// anchor leaves with the landmark) but not a batch over a whole map: here every observation,
// including the one that was the anchor, must be free to move the point, and the map stores p_M.
//
// Same mission (vertex and landmark in one frame M), blocks [T_M_I (7), p_M (3)]:
//   p_I = R_M_I^T (p_M - t_M_I),  p_C = R_C_I p_I + t_C_I,  e = (pi(p_C) - z) / sigma_px
// with the right-perturbed pose (R Exp(dphi), t + dt, vio/pose_manifold.h):
//   d p_I / d dt = -R_M_I^T,   d p_I / d dphi = Hat(p_I),   d p_I / d p_M = R_M_I^T
//   d e / d x = J_pi R_C_I (d p_I / d x) / sigma_px
//
// Across missions (a merged landmark of mission L seen from a vertex of mission V), blocks
// [T_V_I (7), T_G_V (7), T_G_L (7), p_L (3)]:
//   p_G = R_G_L p_L + t_G_L,  p_V = R_G_V^T (p_G - t_G_V),  p_I = R_V_I^T (p_V - t_V_I)
//   d p_G / d dt_G_L = I,  d p_G / d dphi_G_L = -R_G_L Hat(p_L),  d p_G / d p_L = R_G_L
//   d p_V / d dt_G_V = -R_G_V^T,  d p_V / d dphi_G_V = Hat(p_V),  d p_V / d p_G = R_G_V^T
// chained through d p_I / d p_V = R_V_I^T. The base frames are blocks even when held constant, so
// that one factor serves both the fixed and the optimized-base-frame problem.
//
// Evaluate returns false when the point is behind the camera or outside the lens model's domain:
// Ceres then rejects the step that moved it there. The builder drops such observations before the
// first evaluation (Ceres refuses a problem that fails at its initial point).

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/map/vertex.h"
#include "shared/sensors/camera.h"

namespace longmap::optimization {

// One camera of a rig as the factors need it: the model and T_C_I split into R and t. Shared by
// every observation through that camera (one per mission and camera index), so a factor costs a
// pointer, not a copy of the extrinsics; it must outlive the factors.
struct ObservingCamera {
  const sensors::Camera* camera = nullptr;
  Eigen::Matrix3d R_C_I = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_C_I = Eigen::Vector3d::Zero();

  static ObservingCamera FromExtrinsics(const sensors::Camera* camera, const core::SE3& T_I_C);
};

// The pixel of p_I (a point in the IMU frame) and, if asked for, d uv / d p_I. False when the
// point is behind the camera (z_C <= 0) or the model cannot project it.
bool ProjectFromImu(const ObservingCamera& camera, const Eigen::Vector3d& p_I, Eigen::Vector2d* uv,
                    Eigen::Matrix<double, 2, 3>* J_uv_p_I = nullptr);

// What both factors share: the camera, the observed keypoint (its pixel z and sigma, read from the
// map rather than copied: 16 bytes less per factor, 117 MB at 7.3M observations) and the whitened
// residual e = (pi(p_C) - z) / sigma_px of the point in the IMU frame with d e / d p_I. The
// keypoint must outlive the factor and not move (no keypoint is added or erased while a problem
// is alive; unlinking an outlier only resets its landmark id).
template <int... kBlockSizes>
class WhitenedReprojection : public ceres::SizedCostFunction<2, kBlockSizes...> {
 protected:
  WhitenedReprojection(const ObservingCamera* camera, const map::Keypoint* keypoint)
      : camera_(camera), keypoint_(keypoint) {}

  // Writes e to residuals and, if J_e_p_I is not null, d e / d p_I. False when p_I does not
  // project (ProjectFromImu).
  bool Residual(const Eigen::Vector3d& p_I, double* residuals,
                Eigen::Matrix<double, 2, 3>* J_e_p_I) const {
    Eigen::Vector2d uv;
    if (!ProjectFromImu(*camera_, p_I, &uv, J_e_p_I)) return false;
    const double inverse_sigma = 1.0 / keypoint_->uncertainty_px;
    Eigen::Map<Eigen::Vector2d>{residuals} = inverse_sigma * (uv - keypoint_->uv_px);
    if (J_e_p_I != nullptr) *J_e_p_I *= inverse_sigma;
    return true;
  }

 private:
  const ObservingCamera* camera_;
  const map::Keypoint* keypoint_;
};

class PointReprojectionFactor final : public WhitenedReprojection<7, 3> {
 public:
  PointReprojectionFactor(const ObservingCamera* camera, const map::Keypoint* keypoint)
      : WhitenedReprojection(camera, keypoint) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
};

class CrossMissionReprojectionFactor final : public WhitenedReprojection<7, 7, 7, 3> {
 public:
  CrossMissionReprojectionFactor(const ObservingCamera* camera, const map::Keypoint* keypoint)
      : WhitenedReprojection(camera, keypoint) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
};

}  // namespace longmap::optimization
