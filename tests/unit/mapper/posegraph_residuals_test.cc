// Residuals and Jacobians of the pose-graph edges (mapper/posegraph/residuals.h, factors.h)
// against central differences, applied with the perturbation each Jacobian is defined for.

#include <cmath>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "mapper/posegraph/factors.h"
#include "mapper/posegraph/residuals.h"
#include "mapper/posegraph/se2.h"
#include "shared/core/so3.h"
#include "shared/vio/pose_manifold.h"
#include "tests/testing/jacobian_check.h"

namespace longmap::posegraph {
namespace {

using testing::JacobianMatches;

core::SE3 RandomPose(std::mt19937_64* rng, double angle_rad) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(n(*rng), n(*rng), n(*rng)).normalized();
  return core::SE3(core::ExpSO3(axis * angle_rad), Eigen::Vector3d(n(*rng), n(*rng), n(*rng)) * 3);
}

// The pose manifold's Plus, the perturbation Residual3d's Jacobians are defined for.
core::SE3 PlusPose(const core::SE3& T, const Eigen::VectorXd& d) {
  return core::SE3(T.q() * core::ExpSO3(d.tail<3>()), T.t() + d.head<3>());
}

TEST(Residual3d, IsZeroAtTheMeasurementAndEqualsTheInjectedTangentNoise) {
  std::mt19937_64 rng(3);
  const core::SE3 T_i = RandomPose(&rng, 1.0), T_j = RandomPose(&rng, 2.0);
  const core::SE3 Z = T_i.Inverse() * T_j;
  EXPECT_LT(Residual3d(T_i, T_j, Z).norm(), 1e-12);
  core::Vector6d xi;
  xi << 0.1, -0.2, 0.05, 0.02, -0.03, 0.01;
  // T_i^-1 T_j = Z Exp(xi) gives r = xi exactly (what makes covariance^-1 the information).
  EXPECT_LT((Residual3d(T_i, T_j, Z * core::SE3::Exp(-xi)) - xi).norm(), 1e-12);
}

TEST(Residual3d, JacobiansMatchNumericUnderThePoseManifoldPerturbation) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const core::SE3 T_i = RandomPose(&rng, 0.5 * trial + 0.1);
    const core::SE3 T_j = RandomPose(&rng, 1.0);
    // A measurement far from T_i^-1 T_j too: Jacobians must hold away from r = 0.
    const core::SE3 Z = (T_i.Inverse() * T_j) * RandomPose(&rng, 0.2 * trial);
    core::Matrix6d J_i, J_j;
    Residual3d(T_i, T_j, Z, &J_i, &J_j);
    const auto f_i = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return Residual3d(PlusPose(T_i, d), T_j, Z);
    };
    const auto f_j = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return Residual3d(T_i, PlusPose(T_j, d), Z);
    };
    EXPECT_TRUE(JacobianMatches(J_i, f_i, core::Vector6d::Zero(), 1e-6, 1e-5)) << trial;
    EXPECT_TRUE(JacobianMatches(J_j, f_j, core::Vector6d::Zero(), 1e-6, 1e-5)) << trial;
  }
}

TEST(Residual2d, MatchesSe2AlgebraAndWrapsTheAngle) {
  const Pose2 a{{1.0, 2.0}, 3.0}, b{{-2.0, 0.5}, -3.0};  // relative angle crosses +-pi
  const Pose2 Z{{0.3, -0.1}, 0.2};
  const Pose2 expected = Z.Inverse() * (a.Inverse() * b);
  const Eigen::Vector3d r = Residual2d(a.Vector(), b.Vector(), Z);
  EXPECT_NEAR(r.x(), expected.t.x(), 1e-12);
  EXPECT_NEAR(r.y(), expected.t.y(), 1e-12);
  EXPECT_NEAR(r.z(), expected.theta_rad, 1e-12);
  EXPECT_LE(std::abs(r.z()), M_PI);
}

TEST(Residual2d, JacobiansMatchNumeric) {
  const Eigen::Vector3d x_i(1.0, 2.0, 0.7), x_j(-2.0, 0.5, -2.2);
  const Pose2 Z{{0.3, -0.1}, 0.4};
  Eigen::Matrix3d J_i, J_j;
  Residual2d(x_i, x_j, Z, &J_i, &J_j);
  const auto f_i = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return Residual2d(x, x_j, Z);
  };
  const auto f_j = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return Residual2d(x_i, x, Z);
  };
  EXPECT_TRUE(JacobianMatches(J_i, f_i, x_i));
  EXPECT_TRUE(JacobianMatches(J_j, f_j, x_j));
}

TEST(SquareRootInformation, SquaresBackToTheInformationEvenWhenSingular) {
  Eigen::Matrix3d A;
  A << 4, 1, 0, 1, 3, 0, 0, 0, 0;  // PSD, rank 2
  const Eigen::MatrixXd U = SquareRootInformation(A);
  EXPECT_LT((U.transpose() * U - A).cwiseAbs().maxCoeff(), 1e-12);
}

// The Ceres factor: residual s U r, ambient Jacobians that become the tangent ones through the
// manifold's PlusJacobian, and the switch column U r.
TEST(RelativePoseFactor3d, SwitchableFactorJacobiansMatchNumericThroughTheManifold) {
  std::mt19937_64 rng(5);
  const core::SE3 T_i = RandomPose(&rng, 0.8), T_j = RandomPose(&rng, 1.4);
  const core::SE3 Z = (T_i.Inverse() * T_j) * RandomPose(&rng, 0.3);
  core::Matrix6d information = core::Matrix6d::Identity();
  information(0, 1) = information(1, 0) = 0.3;
  information(5, 5) = 40.0;
  const core::Matrix6d U = SquareRootInformation(information);
  const RelativePoseFactor3d factor(Z, U, /*switchable=*/true);
  vio::PoseBlock x_i = vio::ToPoseBlock(T_i), x_j = vio::ToPoseBlock(T_j);
  double s = 0.6;
  const auto evaluate = [&](const double* a, const double* b, double switch_value,
                            double** jacobians) {
    const double* parameters[3] = {a, b, &switch_value};
    core::Vector6d r;
    EXPECT_TRUE(factor.Evaluate(parameters, r.data(), jacobians));
    return r;
  };
  Eigen::Matrix<double, 6, 7, Eigen::RowMajor> A_i, A_j;
  core::Vector6d A_s;
  double* jacobians[3] = {A_i.data(), A_j.data(), A_s.data()};
  const core::Vector6d r = evaluate(x_i.data(), x_j.data(), s, jacobians);
  EXPECT_LT((r - s * U * Residual3d(T_i, T_j, Z)).norm(), 1e-12);

  const vio::PoseManifold manifold;
  const auto f_i = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
    vio::PoseBlock y;
    manifold.Plus(x_i.data(), d.data(), y.data());
    return evaluate(y.data(), x_j.data(), s, nullptr);
  };
  const auto f_j = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
    vio::PoseBlock y;
    manifold.Plus(x_j.data(), d.data(), y.data());
    return evaluate(x_i.data(), y.data(), s, nullptr);
  };
  const auto f_s = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
    return evaluate(x_i.data(), x_j.data(), v(0), nullptr);
  };
  EXPECT_TRUE(JacobianMatches(A_i * vio::PosePlusJacobian(x_i.data()), f_i, core::Vector6d::Zero(),
                              1e-6, 1e-5));
  EXPECT_TRUE(JacobianMatches(A_j * vio::PosePlusJacobian(x_j.data()), f_j, core::Vector6d::Zero(),
                              1e-6, 1e-5));
  EXPECT_TRUE(JacobianMatches(A_s, f_s, Eigen::VectorXd::Constant(1, s)));
}

TEST(RelativePoseFactor2d, SwitchableFactorJacobiansMatchNumeric) {
  const Pose2 Z{{0.3, -0.1}, 0.4};
  Eigen::Matrix3d information;
  information << 10, 1, 0, 1, 20, 2, 0, 2, 30;
  const RelativePoseFactor2d factor(Z, SquareRootInformation(information), true);
  const Eigen::Vector3d x_i(1.0, 2.0, 0.7), x_j(-2.0, 0.5, -2.2);
  const double s = 0.3;
  const auto evaluate = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double v,
                            double** jacobians) {
    const double* parameters[3] = {a.data(), b.data(), &v};
    Eigen::Vector3d r;
    EXPECT_TRUE(factor.Evaluate(parameters, r.data(), jacobians));
    return r;
  };
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> A_i, A_j;
  Eigen::Vector3d A_s;
  double* jacobians[3] = {A_i.data(), A_j.data(), A_s.data()};
  const Eigen::Vector3d r = evaluate(x_i, x_j, s, jacobians);
  EXPECT_NEAR(0.5 * r.squaredNorm(),
              0.5 * s * s * Residual2d(x_i, x_j, Z).dot(information * Residual2d(x_i, x_j, Z)),
              1e-10);
  EXPECT_TRUE(JacobianMatches(
      A_i,
      [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return evaluate(x, x_j, s, nullptr); },
      x_i));
  EXPECT_TRUE(JacobianMatches(
      A_j,
      [&](const Eigen::VectorXd& x) -> Eigen::VectorXd { return evaluate(x_i, x, s, nullptr); },
      x_j));
  EXPECT_TRUE(JacobianMatches(
      A_s,
      [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
        return evaluate(x_i, x_j, v(0), nullptr);
      },
      Eigen::VectorXd::Constant(1, s)));
}

TEST(SwitchPriorFactor, CostIsHalfSquaredDistanceFromThePriorOverVariance) {
  const SwitchPriorFactor prior(1.0, 0.25);
  const double s = 0.4;
  const double* parameters[1] = {&s};
  double r = 0.0, J = 0.0;
  double* jacobians[1] = {&J};
  ASSERT_TRUE(prior.Evaluate(parameters, &r, jacobians));
  EXPECT_NEAR(0.5 * r * r, 0.5 * 0.36 / 0.25, 1e-12);  // hand-computed: 0.72
  EXPECT_NEAR(J, -2.0, 1e-12);                         // -1 / sqrt(0.25)
}

}  // namespace
}  // namespace longmap::posegraph
