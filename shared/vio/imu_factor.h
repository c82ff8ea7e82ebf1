#pragma once

// The preintegrated IMU term between window states i and j as a Ceres cost: the 15-vector
// residual of ImuPreintegration::Residual whitened by the square root of its information,
//   e = U r,   U^T U = Sigma^-1 (U upper triangular, from the Cholesky factor),
// over the parameter blocks [pose_i (7), speed_bias_i (9), pose_j (7), speed_bias_j (9)], with the
// pose blocks on PoseManifold and speed-and-bias blocks [v_M, bg, ba] Euclidean. The analytic
// tangent Jacobians of the residual are lifted to Ceres' ambient coordinates exactly
// (pose_manifold.h).

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

#include "shared/vio/imu_preintegration.h"

namespace longmap::vio {

inline constexpr int kSpeedBiasSize = 9;
using SpeedBiasBlock = Eigen::Matrix<double, kSpeedBiasSize, 1>;

SpeedBiasBlock ToSpeedBiasBlock(const NavState& state);
// The NavState of a pose block and a speed-and-bias block.
NavState FromBlocks(const double* pose, const double* speed_bias);

class ImuFactor final : public ceres::SizedCostFunction<15, 7, 9, 7, 9> {
 public:
  // g_M: gravity in the (gravity-aligned) mission frame, e.g. (0, 0, -9.81) m/s^2. The
  // preintegration must whiten (preintegration.SqrtInformation().ok()): its information comes
  // from the data, so the caller checks it and handles the failure; building a factor of one that
  // does not is a bug.
  ImuFactor(const ImuPreintegration& preintegration, const Eigen::Vector3d& g_M);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  const ImuPreintegration& preintegration() const { return preintegration_; }
  const Matrix15d& sqrt_information() const { return sqrt_information_; }

 private:
  ImuPreintegration preintegration_;
  Eigen::Vector3d g_M_;
  Matrix15d sqrt_information_;
};

}  // namespace longmap::vio
