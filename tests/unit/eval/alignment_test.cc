#include "shared/eval/alignment.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "shared/core/so3.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::eval {
namespace {

std::vector<Eigen::Vector3d> RandomPoints(size_t n, std::mt19937& rng, double extent_m = 10.0) {
  std::uniform_real_distribution<double> u(-extent_m, extent_m);
  std::vector<Eigen::Vector3d> points;
  for (size_t i = 0; i < n; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  return points;
}

// p_E = S_G_E^-1 p_G, so that the alignment of p_E onto p_G must return S_G_E.
std::vector<Eigen::Vector3d> IntoEstimateFrame(const std::vector<Eigen::Vector3d>& p_G,
                                               const Sim3Transform& S_G_E) {
  std::vector<Eigen::Vector3d> p_E;
  for (const Eigen::Vector3d& p : p_G) {
    p_E.push_back(S_G_E.T_G_E.q().conjugate() * (p - S_G_E.T_G_E.t()) / S_G_E.scale);
  }
  return p_E;
}

double Cost(const std::vector<Eigen::Vector3d>& p_E, const std::vector<Eigen::Vector3d>& p_G,
            const Sim3Transform& S) {
  double cost = 0.0;
  for (size_t i = 0; i < p_E.size(); ++i) cost += (p_G[i] - S * p_E[i]).squaredNorm();
  return cost;
}

Sim3Transform KnownSim3(double scale) {
  Sim3Transform S;
  S.scale = scale;
  S.T_G_E = core::SE3(core::ExpSO3(Eigen::Vector3d(0.3, -1.2, 2.1)), Eigen::Vector3d(4, -5, 6));
  return S;
}

TEST(AlignmentTest, UmeyamaRecoversAKnownSe3Exactly) {
  std::mt19937 rng(1);
  const std::vector<Eigen::Vector3d> p_G = RandomPoints(50, rng);
  const Sim3Transform truth = KnownSim3(1.0);
  const Sim3Transform S = AlignUmeyama(IntoEstimateFrame(p_G, truth), p_G, false).value();
  EXPECT_EQ(S.scale, 1.0);
  EXPECT_TRUE(testing::PosesNear(S.T_G_E, truth.T_G_E, 1e-12, 1e-12));
}

TEST(AlignmentTest, UmeyamaRecoversAKnownSim3Exactly) {
  std::mt19937 rng(2);
  const std::vector<Eigen::Vector3d> p_G = RandomPoints(50, rng);
  const Sim3Transform truth = KnownSim3(1.0 / 2.5);
  const Sim3Transform S = AlignUmeyama(IntoEstimateFrame(p_G, truth), p_G, true).value();
  EXPECT_NEAR(S.scale, 0.4, 1e-14);
  EXPECT_TRUE(testing::PosesNear(S.T_G_E, truth.T_G_E, 1e-12, 1e-12));
  const Eigen::Matrix4d M = S.Matrix();
  EXPECT_NEAR((M.topLeftCorner<3, 3>() - 0.4 * truth.T_G_E.R()).norm(), 0.0, 1e-14);
}

TEST(AlignmentTest, UmeyamaWithNoiseMatchesEigensIndependentImplementation) {
  std::mt19937 rng(3);
  const std::vector<Eigen::Vector3d> p_G = RandomPoints(200, rng);
  std::vector<Eigen::Vector3d> p_E = IntoEstimateFrame(p_G, KnownSim3(0.7));
  std::normal_distribution<double> noise(0.0, 0.3);
  for (Eigen::Vector3d& p : p_E) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  Eigen::Matrix3Xd src(3, p_E.size()), dst(3, p_G.size());
  for (size_t i = 0; i < p_E.size(); ++i) {
    src.col(i) = p_E[i];
    dst.col(i) = p_G[i];
  }
  for (bool with_scale : {false, true}) {
    const Eigen::Matrix4d expected = Eigen::umeyama(src, dst, with_scale);
    const Sim3Transform S = AlignUmeyama(p_E, p_G, with_scale).value();
    EXPECT_LT((S.Matrix() - expected).norm(), 1e-10) << "with_scale " << with_scale;
  }
}

TEST(AlignmentTest, MirroredInputGivesTheBestRotationNotAReflection) {
  // p_E = mirror(p_G): the best orthogonal map is a reflection, so Umeyama's S = diag(1, 1, -1)
  // is active in R and in the scale tr(D S) / sigma^2.
  std::mt19937 rng(8);
  const std::vector<Eigen::Vector3d> p_G = RandomPoints(100, rng);
  std::vector<Eigen::Vector3d> p_E;
  Eigen::Matrix3Xd src(3, p_G.size()), dst(3, p_G.size());
  for (size_t i = 0; i < p_G.size(); ++i) {
    p_E.push_back(Eigen::Vector3d(p_G[i].x(), p_G[i].y(), -0.5 * p_G[i].z()));
    src.col(i) = p_E.back();
    dst.col(i) = p_G[i];
  }
  for (bool with_scale : {false, true}) {
    const Sim3Transform S = AlignUmeyama(p_E, p_G, with_scale).value();
    EXPECT_NEAR(S.T_G_E.R().determinant(), 1.0, 1e-12);
    EXPECT_LT((S.Matrix() - Eigen::umeyama(src, dst, with_scale)).norm(), 1e-10);
  }
}

TEST(AlignmentTest, PlanarTrajectoryGivesARotationNotAReflection) {
  // A car on flat ground: every point at z = 0, the cross-covariance has rank 2.
  std::mt19937 rng(4);
  std::vector<Eigen::Vector3d> p_G = RandomPoints(30, rng);
  for (Eigen::Vector3d& p : p_G) p.z() = 0.0;
  const Sim3Transform truth = KnownSim3(1.0);
  const Sim3Transform S = AlignUmeyama(IntoEstimateFrame(p_G, truth), p_G, false).value();
  EXPECT_NEAR(S.T_G_E.R().determinant(), 1.0, 1e-12);
  EXPECT_TRUE(testing::PosesNear(S.T_G_E, truth.T_G_E, 1e-10, 1e-10));
}

TEST(AlignmentTest, DegenerateInputsAreRejected) {
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  EXPECT_EQ(AlignUmeyama(line, line, false).status().message(),
            "se3 alignment needs positions that are not all on one line (the rotation about it is "
            "undetermined)");
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_EQ(Align(two, two, AlignmentMethod::kSim3).status().message(),
            "sim3 alignment needs at least 3 associated poses, got 2");
  const std::vector<Eigen::Vector3d> vertical = {{1, 2, 0}, {1, 2, 1}, {1, 2, 5}};
  EXPECT_EQ(AlignYaw(vertical, vertical).status().message(),
            "yaw alignment needs positions spread in the horizontal (x, y) plane");
  EXPECT_TRUE(Align(two, two, AlignmentMethod::kYaw).ok());
}

TEST(AlignmentTest, NoneIsTheIdentity) {
  std::mt19937 rng(5);
  const std::vector<Eigen::Vector3d> p = RandomPoints(3, rng);
  const Sim3Transform S = Align(p, RandomPoints(3, rng), AlignmentMethod::kNone).value();
  EXPECT_EQ(S.scale, 1.0);
  EXPECT_EQ(S.Matrix(), Eigen::Matrix4d::Identity());
}

TEST(AlignmentTest, YawRecoversAKnownYawAndTranslationExactly) {
  std::mt19937 rng(6);
  const std::vector<Eigen::Vector3d> p_G = RandomPoints(40, rng);
  Sim3Transform truth;
  truth.T_G_E = core::SE3(core::RotationZ(2.5), Eigen::Vector3d(-3, 7, 1.5));
  const Sim3Transform S = AlignYaw(IntoEstimateFrame(p_G, truth), p_G).value();
  EXPECT_EQ(S.scale, 1.0);
  EXPECT_TRUE(testing::PosesNear(S.T_G_E, truth.T_G_E, 1e-12, 1e-12));
}

TEST(AlignmentTest, YawIsTheOptimumOfItsCost) {
  // With noise the closed form must still be the least-squares yaw: no nearby or distant yaw,
  // with its optimal translation, does better.
  std::mt19937 rng(7);
  const std::vector<Eigen::Vector3d> p_G = RandomPoints(100, rng);
  Sim3Transform truth;
  truth.T_G_E = core::SE3(core::RotationZ(-1.0), Eigen::Vector3d(1, 2, 3));
  std::vector<Eigen::Vector3d> p_E = IntoEstimateFrame(p_G, truth);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (Eigen::Vector3d& p : p_E) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  const Sim3Transform S = AlignYaw(p_E, p_G).value();
  const double best = Cost(p_E, p_G, S);
  const double yaw = core::YawOf(S.T_G_E.R());
  Eigen::Vector3d mean_E = Eigen::Vector3d::Zero(), mean_G = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < p_E.size(); ++i) {
    mean_E += p_E[i] / double(p_E.size());
    mean_G += p_G[i] / double(p_G.size());
  }
  for (double delta : {-3.0, -1.0, -0.1, -1e-3, 1e-3, 0.1, 1.0, 3.0}) {
    Sim3Transform other;
    const Eigen::Matrix3d Rz = core::RotationZ(yaw + delta);
    other.T_G_E = core::SE3(Rz, mean_G - Rz * mean_E);
    EXPECT_GT(Cost(p_E, p_G, other), best) << "yaw offset " << delta;
  }
}

TEST(AlignmentTest, YawDoesNotAbsorbATiltedEstimateFrame) {
  // Ground truth on a horizontal circle of radius r, the estimate's frame rolled by alpha about x:
  // p_E = Rx(-alpha) p_G. By symmetry the best yaw and translation are zero, and the residual of
  // p = r (cos phi, sin phi, 0) is |p - Rx(-alpha) p| = 2 r |sin phi| sin(alpha / 2); over N >= 3
  // evenly spaced phi, mean(sin^2 phi) = 1/2, so the RMSE is sqrt(2) r sin(alpha / 2).
  const double r = 5.0, alpha = 0.05;
  const int n = 36;
  std::vector<Eigen::Vector3d> p_G, p_E;
  const Eigen::Matrix3d Rx = Eigen::AngleAxisd(-alpha, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * M_PI * i / n;
    p_G.emplace_back(r * std::cos(phi), r * std::sin(phi), 0.0);
    p_E.push_back(Rx * p_G.back());
  }
  const Sim3Transform yaw = AlignYaw(p_E, p_G).value();
  EXPECT_TRUE(testing::PosesNear(yaw.T_G_E, core::SE3(), 1e-12, 1e-12));
  EXPECT_NEAR(std::sqrt(Cost(p_E, p_G, yaw) / n), std::sqrt(2.0) * r * std::sin(alpha / 2), 1e-12);
  // The 6-DoF alignment removes the tilt entirely.
  EXPECT_NEAR(Cost(p_E, p_G, AlignUmeyama(p_E, p_G, false).value()), 0.0, 1e-20);
}

TEST(AlignmentTest, MethodNames) {
  for (AlignmentMethod m : {AlignmentMethod::kNone, AlignmentMethod::kSe3, AlignmentMethod::kSim3,
                            AlignmentMethod::kYaw}) {
    EXPECT_EQ(AlignmentMethodFromName(AlignmentMethodName(m)).value(), m);
  }
  EXPECT_EQ(AlignmentMethodFromName("se2").status().message(),
            "unknown alignment 'se2', expected se3, sim3, yaw or none");
}

}  // namespace
}  // namespace longmap::eval
