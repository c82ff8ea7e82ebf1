#include "daemon/odom_covariance.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "daemon/topics.h"
#include "shared/core/so3.h"
#include "shared/vio/vio_estimator.h"
#include "tests/testing/jacobian_check.h"
#include "tests/unit/vio/synthetic_vio_scene.h"
#include "tests/unit/vio/vio_run.h"

namespace longmap::daemon {
namespace {

vio::Matrix9d RandomCovariance(uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  vio::Matrix9d A;
  for (int i = 0; i < 81; ++i) A(i / 9, i % 9) = n(rng);
  return 1e-2 * A * A.transpose();
}

core::SE3 SomePose() {
  return core::SE3(Eigen::Quaterniond(0.7, -0.2, 0.4, 0.55).normalized(),
                   Eigen::Vector3d(4.0, -2.0, 1.0));
}

TEST(OdomCovariance, PacksAndUnpacksTheSymmetricMatrixExactly) {
  const vio::Matrix9d P = RandomCovariance(1);
  OdometryMsg msg{};
  static_assert(sizeof(msg.covariance) / sizeof(double) == kPackedCovarianceSize);
  PackCovariance(P, msg.covariance);
  EXPECT_EQ(msg.covariance[1], P(0, 1));
  EXPECT_EQ(msg.covariance[9], P(1, 1));  // the second row starts on the diagonal
  EXPECT_EQ(msg.covariance[44], P(8, 8));
  EXPECT_EQ(UnpackCovariance(msg.covariance), P);
}

TEST(OdomCovariance, JacobianMatchesTheRosPerturbationsNumerically) {
  // [x, theta, v_I] as functions of the estimator's [dp, dphi, dv]: theta is the parent-frame
  // rotation Log(R' R^T), v_I the body-frame velocity R'^T v'.
  const core::SE3 T = SomePose();
  const Eigen::Vector3d v_M(1.5, -0.4, 0.3);
  const Eigen::Vector3d v_I = T.R().transpose() * v_M;
  const auto f = [&](const Eigen::VectorXd& d) {
    const Eigen::Quaterniond q = T.q() * core::ExpSO3(d.segment<3>(3));
    Eigen::VectorXd out(9);
    out << d.head<3>(), core::LogSO3(q * T.q().conjugate()),
        q.toRotationMatrix().transpose() * (v_M + d.tail<3>()) - v_I;
    return out;
  };
  EXPECT_TRUE(longmap::testing::JacobianMatches(RosFromEstimatorJacobian(T, v_M), f,
                                                Eigen::VectorXd::Zero(9)));
}

TEST(OdomCovariance, HandComputedQuarterTurn) {
  // Yaw 90 deg (R e_x = e_y), at rest: the body's x and y variances swap into the parent frame,
  // and the M velocity variances into the body's.
  const core::SE3 T(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                    Eigen::Vector3d(1.0, 2.0, 3.0));
  vio::Matrix9d P = vio::Matrix9d::Zero();
  P.diagonal() << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  const RosOdometryCovariance ros = ToRosOdometryCovariance(P, T, Eigen::Vector3d::Zero());
  core::Vector6d pose_diagonal, twist_diagonal;
  pose_diagonal << 1, 2, 3, 5, 4, 6;
  twist_diagonal << 8, 7, 9, -1, -1, -1;
  EXPECT_LT((ros.pose.diagonal() - pose_diagonal).norm(), 1e-12);
  EXPECT_LT((ros.twist.diagonal() - twist_diagonal).norm(), 1e-12);
  EXPECT_LT((ros.pose - core::Matrix6d(ros.pose.diagonal().asDiagonal())).norm(), 1e-12);
}

TEST(OdomCovariance, EstimatorOutputBecomesAFiniteSymmetricPositiveDefiniteOdomCovariance) {
  // The path of longmapd: VioResult -> OdometryMsg (packed) -> nav_msgs/Odometry covariances.
  vio::testing::SceneOptions scene_options;
  scene_options.duration_s = 4.0;
  const vio::testing::Scene scene = vio::testing::MakeScene(scene_options);
  const vio::testing::RunResult run = vio::testing::RunEstimator(scene, vio::VioEstimatorOptions{});
  const vio::VioResult& last = run.results.back();
  ASSERT_EQ(last.status, vio::VioStatus::kTracking);
  ASSERT_TRUE(last.covariance.has_value());
  OdometryMsg msg{};
  PackCovariance(*last.covariance, msg.covariance);
  const RosOdometryCovariance ros =
      ToRosOdometryCovariance(UnpackCovariance(msg.covariance), last.state.T_M_I, last.state.v_M);
  ASSERT_TRUE(ros.pose.allFinite() && ros.twist.allFinite());
  EXPECT_LT((ros.pose - ros.pose.transpose()).norm(), 1e-12 * ros.pose.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<core::Matrix6d>(ros.pose).eigenvalues().minCoeff(), 0.0);
  const Eigen::Matrix3d linear = ros.twist.topLeftCorner<3, 3>();
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(linear).eigenvalues().minCoeff(), 0.0);
  EXPECT_EQ(ros.twist(5, 5), kUnknownVariance);
  // Plausible sizes for 4 s of stereo VIO: position and speed known to well under a metre.
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::sqrt(ros.pose(i, i)), 0.5);
    EXPECT_LT(std::sqrt(ros.twist(i, i)), 0.5);
  }
}

}  // namespace
}  // namespace longmap::daemon
