#include "shared/vio/imu_factor.h"

#include "shared/core/check.h"
#include "shared/vio/pose_manifold.h"

namespace longmap::vio {

SpeedBiasBlock ToSpeedBiasBlock(const NavState& state) {
  SpeedBiasBlock b;
  b << state.v_M, state.gyro_bias, state.accel_bias;
  return b;
}

NavState FromBlocks(const double* pose, const double* speed_bias) {
  NavState s;
  s.T_M_I = FromPoseBlock(pose);
  s.v_M = Eigen::Map<const Eigen::Vector3d>(speed_bias);
  s.gyro_bias = Eigen::Map<const Eigen::Vector3d>(speed_bias + 3);
  s.accel_bias = Eigen::Map<const Eigen::Vector3d>(speed_bias + 6);
  return s;
}

ImuFactor::ImuFactor(const ImuPreintegration& preintegration, const Eigen::Vector3d& g_M)
    : preintegration_(preintegration), g_M_(g_M) {
  const core::Expected<Matrix15d> sqrt_information = preintegration_.SqrtInformation();
  LONGMAP_CHECK(sqrt_information.ok(),
                "ImuFactor of an unusable preintegration (the caller checks SqrtInformation()): " +
                    sqrt_information.status().ToString());
  sqrt_information_ = *sqrt_information;
}

bool ImuFactor::Evaluate(double const* const* parameters, double* residuals,
                         double** jacobians) const {
  const NavState i = FromBlocks(parameters[0], parameters[1]);
  const NavState j = FromBlocks(parameters[2], parameters[3]);
  const bool want_jacobians = jacobians != nullptr;
  Matrix15d J_i, J_j;
  const Vector15d r = preintegration_.Residual(i, j, g_M_, want_jacobians ? &J_i : nullptr,
                                               want_jacobians ? &J_j : nullptr);
  Eigen::Map<Vector15d>{residuals} = sqrt_information_ * r;
  if (!want_jacobians) return true;
  // Error-state columns: [dp, dphi] belong to the pose block, [dv, dbg, dba] to speed-and-bias.
  using RowMajor15x9 = Eigen::Matrix<double, 15, 9, Eigen::RowMajor>;
  if (jacobians[0] != nullptr) {
    const Eigen::Matrix<double, 15, 6> J = sqrt_information_ * J_i.leftCols<6>();
    LiftPoseJacobian<15>(parameters[0], J, jacobians[0]);
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowMajor15x9>{jacobians[1]} = sqrt_information_ * J_i.rightCols<9>();
  }
  if (jacobians[2] != nullptr) {
    const Eigen::Matrix<double, 15, 6> J = sqrt_information_ * J_j.leftCols<6>();
    LiftPoseJacobian<15>(parameters[2], J, jacobians[2]);
  }
  if (jacobians[3] != nullptr) {
    Eigen::Map<RowMajor15x9>{jacobians[3]} = sqrt_information_ * J_j.rightCols<9>();
  }
  return true;
}

}  // namespace longmap::vio
