#include "shared/core/so3.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "tests/testing/jacobian_check.h"

namespace longmap::core {
namespace {

// Rotation vectors of angles from 0 through the small-angle branches up to just below pi.
std::vector<Eigen::Vector3d> TestRotationVectors() {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> out;
  const double angles[] = {0.0, 1e-12, 1e-9, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2,
                           0.1, 0.5,   1.0,  2.0,  3.0,  M_PI - 1e-3, M_PI - 1e-6};
  for (double angle : angles) {
    for (int i = 0; i < 20; ++i) {
      Eigen::Vector3d axis(normal(rng), normal(rng), normal(rng));
      out.push_back(axis.normalized() * angle);
    }
  }
  return out;
}

TEST(SO3, ExpMatchesAngleAxis) {
  for (const Eigen::Vector3d& phi : TestRotationVectors()) {
    if (phi.norm() == 0.0) continue;
    const Eigen::Quaterniond expected(Eigen::AngleAxisd(phi.norm(), phi.normalized()));
    EXPECT_LT(AngularDistance(ExpSO3(phi), expected), 1e-12) << phi.transpose();
  }
  EXPECT_TRUE(ExpSO3(Eigen::Vector3d::Zero()).isApprox(Eigen::Quaterniond::Identity()));
}

TEST(SO3, LogOfExpIsIdentityIncludingNearZeroAndPi) {
  for (const Eigen::Vector3d& phi : TestRotationVectors()) {
    const Eigen::Vector3d back = LogSO3(ExpSO3(phi));
    EXPECT_LT((back - phi).norm(), 1e-9 * std::max(1.0, phi.norm())) << phi.transpose();
    // -q is the same rotation and must give the same vector.
    Eigen::Quaterniond neg = ExpSO3(phi);
    neg.coeffs() = -neg.coeffs();
    EXPECT_LT((LogSO3(neg) - phi).norm(), 1e-9) << phi.transpose();
  }
}

TEST(SO3, LogAtExactlyPiHasAnglePi) {
  const Eigen::Quaterniond q(0.0, 0.0, 0.0, 1.0);  // 180 deg about z
  const Eigen::Vector3d phi = LogSO3(q);
  EXPECT_NEAR(phi.norm(), M_PI, 1e-12);
  EXPECT_NEAR(std::abs(phi.z()), M_PI, 1e-12);
}

TEST(SO3, HatVeeAndCrossProduct) {
  const Eigen::Vector3d a(0.3, -1.2, 2.0);
  const Eigen::Vector3d b(-0.7, 0.4, 1.1);
  EXPECT_TRUE((Hat(a) * b).isApprox(a.cross(b)));
  EXPECT_TRUE(Vee(Hat(a)).isApprox(a));
}

// Jr(phi) dphi = Log(Exp(phi)^-1 Exp(phi + dphi)): checks the formula and its branches.
TEST(SO3, RightAndLeftJacobiansMatchNumeric) {
  for (const Eigen::Vector3d& phi : TestRotationVectors()) {
    if (phi.norm() > 3.0) continue;  // numeric differences of Log lose accuracy close to pi
    const testing::VectorFunction right = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return LogSO3(ExpSO3(phi).conjugate() * ExpSO3(phi + Eigen::Vector3d(d)));
    };
    const testing::VectorFunction left = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return LogSO3(ExpSO3(phi + Eigen::Vector3d(d)) * ExpSO3(phi).conjugate());
    };
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(3);
    EXPECT_TRUE(testing::JacobianMatches(RightJacobianSO3(phi), right, zero, 1e-7)) << phi.transpose();
    EXPECT_TRUE(testing::JacobianMatches(LeftJacobianSO3(phi), left, zero, 1e-7)) << phi.transpose();
  }
}

TEST(SO3, InverseJacobiansInvert) {
  for (const Eigen::Vector3d& phi : TestRotationVectors()) {
    if (phi.norm() > M_PI - 1e-2) continue;  // Jr^-1 has a pole at 2 pi, Jr is fine; stay clear
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    EXPECT_LT((RightJacobianSO3(phi) * RightJacobianInverseSO3(phi) - I).norm(), 1e-12)
        << phi.transpose();
    EXPECT_LT((LeftJacobianSO3(phi) * LeftJacobianInverseSO3(phi) - I).norm(), 1e-12)
        << phi.transpose();
  }
}

TEST(SO3, InverseRightJacobianIsDerivativeOfLog) {
  // Log(Exp(phi) Exp(d)) ~= phi + Jr^-1(phi) d.
  for (const Eigen::Vector3d& phi : TestRotationVectors()) {
    if (phi.norm() > 3.0) continue;
    const testing::VectorFunction f = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      return LogSO3(ExpSO3(phi) * ExpSO3(Eigen::Vector3d(d)));
    };
    EXPECT_TRUE(testing::JacobianMatches(RightJacobianInverseSO3(phi), f,
                                         Eigen::VectorXd::Zero(3), 1e-7))
        << phi.transpose();
  }
}

TEST(SO3, NearestRotationProjectsNoisyMatrix) {
  const Eigen::Matrix3d R = ExpSO3(Eigen::Vector3d(0.2, -0.4, 1.0)).toRotationMatrix();
  Eigen::Matrix3d noisy = R;
  noisy(0, 1) += 1e-4;
  noisy(2, 2) -= 2e-4;
  const Eigen::Matrix3d P = NearestRotation(noisy);
  EXPECT_NEAR(P.determinant(), 1.0, 1e-12);
  EXPECT_LT((P.transpose() * P - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((P - R).norm(), 1e-3);
}

TEST(SO3, YawOfRotationZ) {
  for (double yaw : {-3.0, -1.0, 0.0, 0.5, 2.5}) {
    EXPECT_NEAR(YawOf(RotationZ(yaw)), yaw, 1e-12);
  }
}

}  // namespace
}  // namespace longmap::core
