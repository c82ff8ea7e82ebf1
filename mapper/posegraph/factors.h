#pragma once

// The Ceres cost functions of the pose-graph optimizer: the relative-pose edge of residuals.h,
// whitened by U (U^T U = Omega) and optionally scaled by a switch variable, and the switch prior.
//
// Switchable constraints (Sunderhauf & Protzel 2012, "Switchable constraints for robust pose graph
// SLAM"), with the linear switch function psi(s) = s and s bounded to [0, 1]:
//   loop edge:     f = s * U r,                      cost 0.5 s^2 r^T Omega r
//   switch prior:  f = (prior - s) / sqrt(variance), cost 0.5 (prior - s)^2 / variance
// A loop that disagrees with the rest of the graph costs less with s -> 0 than it costs to bend
// the graph, once 0.5 r^T Omega r exceeds what the prior charges for switching it off.
//
// Parameter blocks: 3D poses are 7 doubles [p, q] on vio::PoseManifold; 2D poses are plain
// [x, y, theta]; a switch is 1 double with bounds [0, 1] set on the problem.

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "mapper/posegraph/se2.h"
#include "shared/core/se3.h"

namespace longmap::posegraph {

// Residual 6, blocks {T_i (7), T_j (7)} or, when switchable, {T_i, T_j, s (1)}.
class RelativePoseFactor3d final : public ceres::CostFunction {
 public:
  RelativePoseFactor3d(const core::SE3& Z_i_j, const core::Matrix6d& sqrt_information,
                       bool switchable);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  core::SE3 Z_i_j_;
  core::Matrix6d sqrt_information_;
  bool switchable_;
};

// Residual 3, blocks {x_i (3), x_j (3)} or, when switchable, {x_i, x_j, s (1)}.
class RelativePoseFactor2d final : public ceres::CostFunction {
 public:
  RelativePoseFactor2d(const Pose2& Z_i_j, const Eigen::Matrix3d& sqrt_information,
                       bool switchable);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Pose2 Z_i_j_;
  Eigen::Matrix3d sqrt_information_;
  bool switchable_;
};

// Residual 1, block {s (1)}.
class SwitchPriorFactor final : public ceres::CostFunction {
 public:
  SwitchPriorFactor(double prior, double variance);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  double prior_;
  double inverse_sigma_;
};

}  // namespace longmap::posegraph
