// The batch problem's own Ceres pieces against numeric truth: both reprojection factors' analytic
// Jacobians against central differences of the residual under each block's manifold Plus (so the
// right-perturbation convention is tested too), the residual against a hand-built projection, and
// the gauge manifold's promise that position and yaw never move.

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "mapper/optimization/gauge_manifold.h"
#include "mapper/optimization/point_reprojection_factor.h"
#include "shared/core/so3.h"
#include "shared/map/vertex.h"
#include "shared/vio/pose_manifold.h"
#include "tests/testing/cost_function_check.h"
#include "tests/testing/jacobian_check.h"

namespace longmap::optimization {
namespace {

sensors::Camera EurocCamera() {
  return sensors::Camera::Create(sensors::CameraModelType::kPinholeRadtan, 752, 480,
                                 {458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907,
                                  0.00019359, 1.76187114e-05})
      .value();
}

core::SE3 RandomPose(std::mt19937* rng, double rotation_rad, double translation_m) {
  std::normal_distribution<double> n(0.0, 1.0);
  return core::SE3(core::ExpSO3(rotation_rad * Eigen::Vector3d(n(*rng), n(*rng), n(*rng))),
                   translation_m * Eigen::Vector3d(n(*rng), n(*rng), n(*rng)));
}

// Camera looking along the body's x axis, slightly offset.
core::SE3 ForwardExtrinsics() {
  Eigen::Matrix3d R_I_C;
  R_I_C << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return core::SE3(R_I_C, Eigen::Vector3d(0.05, -0.02, 0.01));
}

using testing::ToVector;

// Each block's tangent Jacobian against differences of the residual under its manifold's Plus.
void CheckJacobians(const ceres::CostFunction& cost, const std::vector<std::vector<double>>& params,
                    const std::vector<bool>& is_pose) {
  testing::ExpectCostFunctionJacobiansMatch(cost, params, is_pose, 1e-5, 1e-5);
}

TEST(PointReprojectionFactor, ResidualIsTheWhitenedPixelErrorAndJacobiansMatchNumeric) {
  std::mt19937 rng(11);
  const sensors::Camera camera = EurocCamera();
  const ObservingCamera observing = ObservingCamera::FromExtrinsics(&camera, ForwardExtrinsics());
  const core::SE3 T_M_I = RandomPose(&rng, 0.3, 2.0);
  // A point 6 m ahead of the camera, off its axis.
  const core::SE3 T_M_C = T_M_I * ForwardExtrinsics();
  const Eigen::Vector3d p_M = T_M_C * Eigen::Vector3d(0.8, -0.4, 6.0);
  Eigen::Vector2d uv_true;
  ASSERT_TRUE(camera.Project(T_M_C.Inverse() * p_M, &uv_true));
  const Eigen::Vector2d z = uv_true + Eigen::Vector2d(1.5, -2.0);
  const double sigma_px = 0.5;
  map::Keypoint keypoint;
  keypoint.uv_px = z;
  keypoint.uncertainty_px = sigma_px;
  const PointReprojectionFactor factor(&observing, &keypoint);
  const vio::PoseBlock pose = vio::ToPoseBlock(T_M_I);
  const double* params[] = {pose.data(), p_M.data()};
  Eigen::Vector2d e;
  ASSERT_TRUE(factor.Evaluate(params, e.data(), nullptr));
  EXPECT_LT((e - (uv_true - z) / sigma_px).norm(), 1e-9);
  CheckJacobians(factor, {ToVector(pose), ToVector(p_M)}, {true, false});

  // Behind the camera: the factor refuses, so Ceres rejects the step.
  const Eigen::Vector3d behind = T_M_C * Eigen::Vector3d(0.1, 0.1, -3.0);
  const double* behind_params[] = {pose.data(), behind.data()};
  EXPECT_FALSE(factor.Evaluate(behind_params, e.data(), nullptr));
}

TEST(CrossMissionReprojectionFactor, AgreesWithTheSameMissionFactorAndJacobiansMatchNumeric) {
  std::mt19937 rng(12);
  const sensors::Camera camera = EurocCamera();
  const ObservingCamera observing = ObservingCamera::FromExtrinsics(&camera, ForwardExtrinsics());
  const core::SE3 T_G_V = RandomPose(&rng, 0.5, 5.0), T_G_L = RandomPose(&rng, 0.5, 5.0);
  const core::SE3 T_V_I = RandomPose(&rng, 0.3, 2.0);
  const core::SE3 T_V_C = T_V_I * ForwardExtrinsics();
  const Eigen::Vector3d p_V = T_V_C * Eigen::Vector3d(-0.5, 0.3, 4.0);
  const Eigen::Vector3d p_L = T_G_L.Inverse() * (T_G_V * p_V);
  const Eigen::Vector2d z(300.0, 200.0);
  map::Keypoint keypoint;
  keypoint.uv_px = z;
  keypoint.uncertainty_px = 1.0;
  const CrossMissionReprojectionFactor cross(&observing, &keypoint);
  const PointReprojectionFactor same(&observing, &keypoint);
  const vio::PoseBlock pose = vio::ToPoseBlock(T_V_I), gv = vio::ToPoseBlock(T_G_V),
                       gl = vio::ToPoseBlock(T_G_L);
  const double* cross_params[] = {pose.data(), gv.data(), gl.data(), p_L.data()};
  const double* same_params[] = {pose.data(), p_V.data()};
  Eigen::Vector2d e_cross, e_same;
  ASSERT_TRUE(cross.Evaluate(cross_params, e_cross.data(), nullptr));
  ASSERT_TRUE(same.Evaluate(same_params, e_same.data(), nullptr));
  EXPECT_LT((e_cross - e_same).norm(), 1e-8);  // the same point, expressed through G
  CheckJacobians(cross, {ToVector(pose), ToVector(gv), ToVector(gl), ToVector(p_L)},
                 {true, true, true, false});
}

TEST(PositionYawFixedManifold, MovesOnlyRollAndPitchAndItsJacobianMatchesNumeric) {
  const PositionYawFixedManifold manifold;
  const Eigen::Quaterniond q = Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitX());
  const vio::PoseBlock x = vio::ToPoseBlock(core::SE3(q, Eigen::Vector3d(1.0, -2.0, 0.5)));
  const Eigen::Vector2d delta(0.1, -0.05);
  vio::PoseBlock y;
  ASSERT_TRUE(manifold.Plus(x.data(), delta.data(), y.data()));
  const Eigen::Vector3d rpy_x = RollPitchYaw(vio::FromPoseBlock(x.data()).R());
  const Eigen::Vector3d rpy_y = RollPitchYaw(vio::FromPoseBlock(y.data()).R());
  EXPECT_NEAR(rpy_x.z(), 2.5, 1e-12);  // RollPitchYaw inverts the ZYX composition
  EXPECT_NEAR(rpy_x.y(), -0.2, 1e-12);
  EXPECT_NEAR(rpy_x.x(), 0.15, 1e-12);
  EXPECT_NEAR(rpy_y.z(), rpy_x.z(), 1e-12);  // yaw: exactly unchanged
  EXPECT_NEAR(rpy_y.x(), rpy_x.x() + 0.1, 1e-12);
  EXPECT_NEAR(rpy_y.y(), rpy_x.y() - 0.05, 1e-12);
  EXPECT_EQ(y.head<3>(), x.head<3>());  // position: bit-for-bit
  // Plus(x, 0) is x itself (the sign of the quaternion included), Minus inverts Plus.
  vio::PoseBlock x0;
  const Eigen::Vector2d zero = Eigen::Vector2d::Zero();
  ASSERT_TRUE(manifold.Plus(x.data(), zero.data(), x0.data()));
  EXPECT_LT((x0 - x).norm(), 1e-12);
  Eigen::Vector2d back;
  ASSERT_TRUE(manifold.Minus(y.data(), x.data(), back.data()));
  EXPECT_LT((back - delta).norm(), 1e-12);
  // PlusJacobian against differences of Plus, and MinusJacobian as its left inverse.
  Eigen::Matrix<double, 7, 2, Eigen::RowMajor> P;
  ASSERT_TRUE(manifold.PlusJacobian(x.data(), P.data()));
  const testing::VectorFunction plus = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
    vio::PoseBlock out;
    manifold.Plus(x.data(), d.data(), out.data());
    return out;
  };
  EXPECT_TRUE(testing::JacobianMatches(P, plus, Eigen::VectorXd::Zero(2)));
  Eigen::Matrix<double, 2, 7, Eigen::RowMajor> M;
  ASSERT_TRUE(manifold.MinusJacobian(x.data(), M.data()));
  EXPECT_LT((M * P - Eigen::Matrix2d::Identity()).norm(), 1e-12);
}

}  // namespace
}  // namespace longmap::optimization
