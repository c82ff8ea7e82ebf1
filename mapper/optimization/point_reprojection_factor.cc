#include "mapper/optimization/point_reprojection_factor.h"

#include <Eigen/Geometry>

#include "shared/core/so3.h"
#include "shared/vio/pose_manifold.h"

namespace longmap::optimization {
namespace {

using RowMajor2x3 = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;
using Matrix26 = Eigen::Matrix<double, 2, 6>;

// Rotation and translation of a 7-double pose block [t, q_xyzw].
struct PoseView {
  explicit PoseView(const double* block)
      : R(Eigen::Map<const Eigen::Quaterniond>(block + 3).normalized().toRotationMatrix()),
        t(block) {}
  Eigen::Matrix3d R;
  Eigen::Map<const Eigen::Vector3d> t;
};

// d e / d [dt, dphi] of a pose block lifted to its 7 ambient coordinates, into `out` (2 x 7).
void SetPoseJacobian(const double* pose, const Eigen::Matrix<double, 2, 3>& J_dt,
                     const Eigen::Matrix<double, 2, 3>& J_dphi, double* out) {
  Matrix26 J;
  J.leftCols<3>() = J_dt;
  J.rightCols<3>() = J_dphi;
  vio::LiftPoseJacobian<2>(pose, J, out);
}

}  // namespace

ObservingCamera ObservingCamera::FromExtrinsics(const sensors::Camera* camera,
                                                const core::SE3& T_I_C) {
  const core::SE3 T_C_I = T_I_C.Inverse();
  return {camera, T_C_I.R(), T_C_I.t()};
}

bool ProjectFromImu(const ObservingCamera& camera, const Eigen::Vector3d& p_I, Eigen::Vector2d* uv,
                    Eigen::Matrix<double, 2, 3>* J_uv_p_I) {
  const Eigen::Vector3d p_C = camera.R_C_I * p_I + camera.t_C_I;
  if (p_C.z() <= 0.0) return false;
  if (J_uv_p_I == nullptr) return camera.camera->Project(p_C, uv);
  sensors::ProjectionJacobianPoint J_uv_p_C;
  if (!camera.camera->Project(p_C, uv, &J_uv_p_C)) return false;
  *J_uv_p_I = J_uv_p_C * camera.R_C_I;
  return true;
}

bool PointReprojectionFactor::Evaluate(double const* const* parameters, double* residuals,
                                       double** jacobians) const {
  const PoseView T_M_I(parameters[0]);
  const Eigen::Map<const Eigen::Vector3d> p_M(parameters[1]);
  const Eigen::Matrix3d Rt = T_M_I.R.transpose();
  const Eigen::Vector3d p_I = Rt * (p_M - T_M_I.t);
  const bool want_jacobians = jacobians != nullptr;
  Eigen::Matrix<double, 2, 3> J_p_I;
  if (!Residual(p_I, residuals, want_jacobians ? &J_p_I : nullptr)) return false;
  if (!want_jacobians) return true;
  if (jacobians[0] != nullptr) {
    SetPoseJacobian(parameters[0], -J_p_I * Rt, J_p_I * core::Hat(p_I), jacobians[0]);
  }
  if (jacobians[1] != nullptr) Eigen::Map<RowMajor2x3>{jacobians[1]} = J_p_I * Rt;
  return true;
}

bool CrossMissionReprojectionFactor::Evaluate(double const* const* parameters, double* residuals,
                                              double** jacobians) const {
  const PoseView T_V_I(parameters[0]);
  const PoseView T_G_V(parameters[1]);
  const PoseView T_G_L(parameters[2]);
  const Eigen::Map<const Eigen::Vector3d> p_L(parameters[3]);
  const Eigen::Vector3d p_G = T_G_L.R * p_L + T_G_L.t;
  const Eigen::Matrix3d R_V_G = T_G_V.R.transpose();
  const Eigen::Vector3d p_V = R_V_G * (p_G - T_G_V.t);
  const Eigen::Matrix3d R_I_V = T_V_I.R.transpose();
  const Eigen::Vector3d p_I = R_I_V * (p_V - T_V_I.t);
  const bool want_jacobians = jacobians != nullptr;
  Eigen::Matrix<double, 2, 3> J_p_I;
  if (!Residual(p_I, residuals, want_jacobians ? &J_p_I : nullptr)) return false;
  if (!want_jacobians) return true;
  const Eigen::Matrix<double, 2, 3> J_p_V = J_p_I * R_I_V;
  const Eigen::Matrix<double, 2, 3> J_p_G = J_p_V * R_V_G;
  if (jacobians[0] != nullptr) {
    SetPoseJacobian(parameters[0], -J_p_V, J_p_I * core::Hat(p_I), jacobians[0]);
  }
  if (jacobians[1] != nullptr) {
    SetPoseJacobian(parameters[1], -J_p_G, J_p_V * core::Hat(p_V), jacobians[1]);
  }
  if (jacobians[2] != nullptr) {
    SetPoseJacobian(parameters[2], J_p_G, -J_p_G * T_G_L.R * core::Hat(p_L), jacobians[2]);
  }
  if (jacobians[3] != nullptr) Eigen::Map<RowMajor2x3>{jacobians[3]} = J_p_G * T_G_L.R;
  return true;
}

}  // namespace longmap::optimization
