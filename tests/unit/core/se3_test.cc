#include "shared/core/se3.h"

#include <random>

#include <gtest/gtest.h>

#include "tests/testing/jacobian_check.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::core {
namespace {

std::vector<SE3> RandomPoses(int n, double max_angle) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> angle(0.0, max_angle);
  std::vector<SE3> poses;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    poses.emplace_back(ExpSO3(axis * angle(rng)),
                       Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * 5.0);
  }
  return poses;
}

TEST(SE3, ComposeAndInverseFollowFrameConvention) {
  // T_A_B maps B into A: p_A = T_A_B * p_B and T_A_C = T_A_B * T_B_C.
  const SE3 T_A_B(ExpSO3(Eigen::Vector3d(0.0, 0.0, M_PI / 2)), Eigen::Vector3d(1, 0, 0));
  const Eigen::Vector3d p_B(1, 0, 0);
  EXPECT_TRUE((T_A_B * p_B).isApprox(Eigen::Vector3d(1, 1, 0), 1e-12));
  const SE3 T_B_C(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 2));
  const Eigen::Vector3d p_C(0.5, 0.1, -0.3);
  EXPECT_TRUE(((T_A_B * T_B_C) * p_C).isApprox(T_A_B * (T_B_C * p_C), 1e-12));
  EXPECT_TRUE(testing::PosesNear(T_A_B * T_A_B.Inverse(), SE3(), 1e-12, 1e-12));
}

TEST(SE3, ExpOfLogIsIdentityOverRandomPosesIncludingSmallAndLargeAngles) {
  for (double max_angle : {1e-9, 1e-5, 0.1, 1.0, 3.0, M_PI - 1e-6}) {
    for (const SE3& T : RandomPoses(200, max_angle)) {
      const SE3 back = SE3::Exp(T.Log());
      EXPECT_TRUE(testing::PosesNear(back, T, 1e-9, 1e-9)) << "max angle " << max_angle;
    }
  }
}

TEST(SE3, LogOfExpIsIdentity) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 500; ++i) {
    Vector6d xi;
    for (int k = 0; k < 6; ++k) xi[k] = normal(rng);
    if (xi.tail<3>().norm() >= M_PI) continue;
    EXPECT_LT((SE3::Exp(xi).Log() - xi).norm(), 1e-9);
  }
}

TEST(SE3, ExpOfPureTranslationAndPureRotation) {
  Vector6d xi = Vector6d::Zero();
  xi.head<3>() = Eigen::Vector3d(1, 2, 3);
  EXPECT_TRUE(SE3::Exp(xi).t().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_LT(SE3::Exp(xi).q().vec().norm(), 1e-15);
  // A rotation of pi/2 about z applied to rho = (1, 0, 0): the screw's translation is
  // Jl(phi) rho = (sin(t)/t, (1 - cos(t))/t, 0) for t = pi/2.
  xi << 1, 0, 0, 0, 0, M_PI / 2;
  const double t = M_PI / 2;
  EXPECT_TRUE(SE3::Exp(xi).t().isApprox(Eigen::Vector3d(std::sin(t) / t, (1 - std::cos(t)) / t, 0),
                                        1e-12));
}

TEST(RightJacobianInverseSE3, MatchesNumericDerivativeOfLogAtAllAngles) {
  // Both sides of the 1e-2 rad switch to the series, near zero, zero, and a large angle.
  for (const double angle : {0.0, 1e-7, 5e-3, 0.0101, 0.3, 2.5}) {
    Vector6d xi;
    xi.head<3>() = Eigen::Vector3d(0.7, -1.3, 2.1);
    xi.tail<3>() = angle * Eigen::Vector3d(0.3, -0.5, 0.81).normalized();
    const auto f = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return (SE3::Exp(xi) * SE3::Exp(d)).Log();
    };
    EXPECT_TRUE(testing::JacobianMatches(RightJacobianInverseSE3(xi), f, Vector6d::Zero(),
                                         /*abs_tol=*/1e-7, /*rel_tol=*/1e-6))
        << "angle " << angle;
    const auto g = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return (SE3::Exp(d) * SE3::Exp(xi)).Log();
    };
    EXPECT_TRUE(
        testing::JacobianMatches(LeftJacobianInverseSE3(xi), g, Vector6d::Zero(), 1e-7, 1e-6))
        << "angle " << angle;
  }
}

TEST(SE3, AdjointMovesTangentVectorsAcrossThePose) {
  // T * Exp(xi) == Exp(Ad_T xi) * T.
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  for (const SE3& T : RandomPoses(50, 3.0)) {
    Vector6d xi;
    for (int k = 0; k < 6; ++k) xi[k] = 0.3 * normal(rng);
    EXPECT_TRUE(testing::PosesNear(T * SE3::Exp(xi), SE3::Exp(T.Adjoint() * xi) * T, 1e-9, 1e-9));
  }
}

TEST(SE3, MatrixRoundTripAndProjectionOfNoisyRotation) {
  for (const SE3& T : RandomPoses(20, 3.0)) {
    EXPECT_TRUE(testing::PosesNear(SE3::FromMatrix(T.Matrix()), T, 1e-12, 1e-12));
  }
  Eigen::Matrix4d M =
      SE3(ExpSO3(Eigen::Vector3d(0.1, 0.2, 0.3)), Eigen::Vector3d(1, 2, 3)).Matrix();
  M(0, 0) += 1e-6;  // what six decimals in a yaml do to a rotation
  const SE3 T = SE3::FromMatrix(M);
  EXPECT_NEAR(T.q().norm(), 1.0, 1e-15);
  EXPECT_NEAR(T.R().determinant(), 1.0, 1e-12);
}

TEST(SE3, InterpolateEndpointsAndMidpoint) {
  const SE3 a(ExpSO3(Eigen::Vector3d(0, 0, 0.2)), Eigen::Vector3d(0, 0, 0));
  const SE3 b(ExpSO3(Eigen::Vector3d(0, 0, 1.0)), Eigen::Vector3d(2, 4, 0));
  EXPECT_TRUE(testing::PosesNear(Interpolate(a, b, 0.0), a, 1e-12, 1e-12));
  EXPECT_TRUE(testing::PosesNear(Interpolate(a, b, 1.0), b, 1e-12, 1e-12));
  const SE3 mid = Interpolate(a, b, 0.5);
  EXPECT_TRUE(mid.t().isApprox(Eigen::Vector3d(1, 2, 0)));
  EXPECT_NEAR(YawOf(mid.R()), 0.6, 1e-12);
}

TEST(SE3, RightPerturbationJacobianOfPointTransform) {
  // d(T Exp(d) p)/dd at d = 0 is R [I, -p^] for d = [rho; phi].
  const SE3 T(ExpSO3(Eigen::Vector3d(0.3, -0.2, 0.9)), Eigen::Vector3d(1, -2, 0.5));
  const Eigen::Vector3d p(0.4, 1.5, -2.0);
  Eigen::Matrix<double, 3, 6> J;
  J.leftCols<3>() = T.R();
  J.rightCols<3>() = -T.R() * Hat(p);
  const testing::VectorFunction f = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
    return T * SE3::Exp(Vector6d(d)) * p;
  };
  EXPECT_TRUE(testing::JacobianMatches(J, f, Eigen::VectorXd::Zero(6)));
}

}  // namespace
}  // namespace longmap::core
