#include "mapper/posegraph/factors.h"

#include <cmath>

#include "mapper/posegraph/residuals.h"
#include "shared/vio/pose_manifold.h"

namespace longmap::posegraph {

RelativePoseFactor3d::RelativePoseFactor3d(const core::SE3& Z_i_j,
                                           const core::Matrix6d& sqrt_information, bool switchable)
    : Z_i_j_(Z_i_j), sqrt_information_(sqrt_information), switchable_(switchable) {
  set_num_residuals(6);
  mutable_parameter_block_sizes()->assign({vio::kPoseAmbientSize, vio::kPoseAmbientSize});
  if (switchable_) mutable_parameter_block_sizes()->push_back(1);
}

bool RelativePoseFactor3d::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  const core::SE3 T_i = vio::FromPoseBlock(parameters[0]);
  const core::SE3 T_j = vio::FromPoseBlock(parameters[1]);
  const double s = switchable_ ? parameters[2][0] : 1.0;
  const bool need_i = jacobians != nullptr && jacobians[0] != nullptr;
  const bool need_j = jacobians != nullptr && jacobians[1] != nullptr;
  core::Matrix6d J_i, J_j;
  const core::Vector6d r =
      Residual3d(T_i, T_j, Z_i_j_, need_i ? &J_i : nullptr, need_j ? &J_j : nullptr);
  const core::Vector6d whitened = sqrt_information_ * r;
  Eigen::Map<core::Vector6d>{residuals} = s * whitened;
  if (jacobians == nullptr) return true;
  if (need_i) {
    vio::LiftPoseJacobian<6>(parameters[0], s * sqrt_information_ * J_i, jacobians[0]);
  }
  if (need_j) {
    vio::LiftPoseJacobian<6>(parameters[1], s * sqrt_information_ * J_j, jacobians[1]);
  }
  if (switchable_ && jacobians[2] != nullptr) Eigen::Map<core::Vector6d>{jacobians[2]} = whitened;
  return true;
}

RelativePoseFactor2d::RelativePoseFactor2d(const Pose2& Z_i_j,
                                           const Eigen::Matrix3d& sqrt_information, bool switchable)
    : Z_i_j_(Z_i_j), sqrt_information_(sqrt_information), switchable_(switchable) {
  set_num_residuals(3);
  mutable_parameter_block_sizes()->assign({3, 3});
  if (switchable_) mutable_parameter_block_sizes()->push_back(1);
}

bool RelativePoseFactor2d::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  using RowMajor3d = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
  const Eigen::Map<const Eigen::Vector3d> x_i(parameters[0]), x_j(parameters[1]);
  const double s = switchable_ ? parameters[2][0] : 1.0;
  Eigen::Matrix3d J_i, J_j;
  const Eigen::Vector3d r = Residual2d(x_i, x_j, Z_i_j_, &J_i, &J_j);
  const Eigen::Vector3d whitened = sqrt_information_ * r;
  Eigen::Map<Eigen::Vector3d>{residuals} = s * whitened;
  if (jacobians == nullptr) return true;
  if (jacobians[0] != nullptr) Eigen::Map<RowMajor3d>{jacobians[0]} = s * sqrt_information_ * J_i;
  if (jacobians[1] != nullptr) Eigen::Map<RowMajor3d>{jacobians[1]} = s * sqrt_information_ * J_j;
  if (switchable_ && jacobians[2] != nullptr) Eigen::Map<Eigen::Vector3d>{jacobians[2]} = whitened;
  return true;
}

SwitchPriorFactor::SwitchPriorFactor(double prior, double variance)
    : prior_(prior), inverse_sigma_(1.0 / std::sqrt(variance)) {
  set_num_residuals(1);
  mutable_parameter_block_sizes()->assign({1});
}

bool SwitchPriorFactor::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  residuals[0] = (prior_ - parameters[0][0]) * inverse_sigma_;
  if (jacobians != nullptr && jacobians[0] != nullptr) jacobians[0][0] = -inverse_sigma_;
  return true;
}

}  // namespace longmap::posegraph
