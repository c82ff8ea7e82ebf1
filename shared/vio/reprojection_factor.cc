#include "shared/vio/reprojection_factor.h"

#include "shared/core/so3.h"
#include "shared/vio/pose_manifold.h"

namespace longmap::vio {

bool AnchoredReprojectionResidual(const AnchoredObservation& obs, const core::SE3& T_M_Ia,
                                  const core::SE3& T_M_It, double rho, Eigen::Vector2d* residual,
                                  ReprojectionJacobians* jacobians) {
  const Eigen::Matrix3d R_M_Ia = T_M_Ia.R();
  const Eigen::Matrix3d Rt_M_It = T_M_It.R().transpose();
  const Eigen::Matrix3d R_Ct_I = obs.T_I_Ct.R().transpose();
  const Eigen::Vector3d q_a = obs.T_I_Ca.q() * obs.bearing_Ca + rho * obs.T_I_Ca.t();
  const Eigen::Vector3d dt_M = T_M_Ia.t() - T_M_It.t();
  const Eigen::Vector3d u = Rt_M_It * (R_M_Ia * q_a + rho * dt_M);
  const Eigen::Vector3d h = R_Ct_I * (u - rho * obs.T_I_Ct.t());
  Eigen::Vector2d uv;
  sensors::ProjectionJacobianPoint J_proj;
  if (!obs.camera->Project(h, &uv, jacobians != nullptr ? &J_proj : nullptr)) return false;
  const double inv_sigma = 1.0 / obs.sigma_px;
  *residual = (uv - obs.uv_px) * inv_sigma;
  if (jacobians == nullptr) return true;
  const Eigen::Matrix<double, 2, 3> J_h = inv_sigma * J_proj;
  const Eigen::Matrix<double, 2, 3> J_h_R = J_h * R_Ct_I;
  const Eigen::Matrix<double, 2, 3> J_h_R_Rt = J_h_R * Rt_M_It;
  jacobians->anchor_pose.leftCols<3>() = rho * J_h_R_Rt;
  jacobians->anchor_pose.rightCols<3>() = -J_h_R_Rt * R_M_Ia * core::Hat(q_a);
  jacobians->target_pose.leftCols<3>() = -rho * J_h_R_Rt;
  jacobians->target_pose.rightCols<3>() = J_h_R * core::Hat(u);
  jacobians->inverse_distance =
      J_h_R * (Rt_M_It * (R_M_Ia * obs.T_I_Ca.t() + dt_M) - obs.T_I_Ct.t());
  return true;
}

bool ReprojectionFactor::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  const core::SE3 T_M_Ia = FromPoseBlock(parameters[0]);
  const core::SE3 T_M_It = FromPoseBlock(parameters[1]);
  const double rho = parameters[2][0];
  Eigen::Map<Eigen::Vector2d> e(residuals);
  Eigen::Vector2d r;
  ReprojectionJacobians J;
  if (!AnchoredReprojectionResidual(obs_, T_M_Ia, T_M_It, rho, &r,
                                    jacobians != nullptr ? &J : nullptr)) {
    return false;
  }
  e = r;
  if (jacobians == nullptr) return true;
  if (jacobians[0] != nullptr) LiftPoseJacobian<2>(parameters[0], J.anchor_pose, jacobians[0]);
  if (jacobians[1] != nullptr) LiftPoseJacobian<2>(parameters[1], J.target_pose, jacobians[1]);
  if (jacobians[2] != nullptr) Eigen::Map<Eigen::Vector2d>{jacobians[2]} = J.inverse_distance;
  return true;
}

bool SameFrameReprojectionFactor::Evaluate(double const* const* parameters, double* residuals,
                                           double** jacobians) const {
  // Any pose works when anchor and target frame coincide: use the identity.
  const core::SE3 identity;
  Eigen::Vector2d r;
  ReprojectionJacobians J;
  if (!AnchoredReprojectionResidual(obs_, identity, identity, parameters[0][0], &r,
                                    jacobians != nullptr ? &J : nullptr)) {
    return false;
  }
  Eigen::Map<Eigen::Vector2d>{residuals} = r;
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Vector2d>{jacobians[0]} = J.inverse_distance;
  }
  return true;
}

}  // namespace longmap::vio
