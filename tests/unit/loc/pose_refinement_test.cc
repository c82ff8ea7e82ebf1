#include "shared/loc/pose_refinement.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/jacobian_check.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::loc {
namespace {

struct Scene {
  core::SE3 T_G_C;
  std::vector<Eigen::Vector3d> points_G;
  std::vector<Eigen::Vector3d> bearings_C;  // exact
};

Scene MakeScene(int n, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scene s;
  s.T_G_C = core::SE3::Exp((core::Vector6d() << 1.0, -2.0, 0.5, 0.2, -0.3, 0.1).finished());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_C(4.0 * u(*rng), 3.0 * u(*rng), 8.0 + 4.0 * u(*rng));
    s.points_G.push_back(s.T_G_C * p_C);
    s.bearings_C.push_back(p_C.normalized());
  }
  return s;
}

TEST(PoseRefinementTest, ResidualJacobianMatchesNumeric) {
  std::mt19937_64 rng(8);
  const Scene s = MakeScene(5, &rng);
  // Evaluate away from the optimum so that the Jacobian is not tested only where r = 0.
  const core::SE3 T = s.T_G_C * core::SE3::Exp((core::Vector6d() << 0.1, -0.05, 0.2, 0.02, 0.03, -0.01).finished());
  for (int i = 0; i < 5; ++i) {
    const Eigen::Matrix<double, 3, 2> basis = TangentBasis(s.bearings_C[i]);
    Eigen::Vector2d r;
    Eigen::Matrix<double, 2, 6> J;
    ASSERT_TRUE(BearingResidual(T, basis, s.points_G[i], &r, &J));
    const auto f = [&](const Eigen::VectorXd& xi) {
      Eigen::Vector2d out;
      EXPECT_TRUE(BearingResidual(T * core::SE3::Exp(xi), basis, s.points_G[i], &out));
      return Eigen::VectorXd(out);
    };
    EXPECT_TRUE(testing::JacobianMatches(J, f, Eigen::VectorXd::Zero(6), 1e-7, 1e-5));
  }
}

TEST(PoseRefinementTest, ConvergesToTheExactPoseFromAPerturbedStart) {
  std::mt19937_64 rng(9);
  const Scene s = MakeScene(50, &rng);
  std::vector<uint32_t> all(50);
  for (uint32_t i = 0; i < 50; ++i) all[i] = i;
  const core::SE3 start = s.T_G_C * core::SE3::Exp((core::Vector6d() << 0.3, -0.2, 0.4, 0.05, -0.04, 0.06).finished());
  const PoseRefinementResult result = RefinePose(start, s.bearings_C, s.points_G, all, PoseRefinementOptions{});
  EXPECT_TRUE(testing::PosesNear(result.T_G_C, s.T_G_C, 1e-8, 1e-9));
  EXPECT_LT(result.final_cost, 1e-16);
  EXPECT_GT(result.initial_cost, 1e-3);
  EXPECT_TRUE(result.covariance_valid);
}

// The reported covariance is the spread of the estimate under bearing noise of the stated sigma.
TEST(PoseRefinementTest, CovarianceMatchesMonteCarloSpread) {
  std::mt19937_64 rng(10);
  const Scene s = MakeScene(60, &rng);
  std::vector<uint32_t> all(60);
  for (uint32_t i = 0; i < 60; ++i) all[i] = i;
  PoseRefinementOptions options;
  options.bearing_sigma_rad = 1.0 / 460.0;
  std::normal_distribution<double> noise(0.0, options.bearing_sigma_rad);
  core::Matrix6d empirical = core::Matrix6d::Zero();
  core::Matrix6d predicted = core::Matrix6d::Zero();
  const int trials = 300;
  for (int t = 0; t < trials; ++t) {
    std::vector<Eigen::Vector3d> noisy;
    for (const auto& f : s.bearings_C) {
      const Eigen::Matrix<double, 3, 2> B = TangentBasis(f);
      noisy.push_back((f + B * Eigen::Vector2d(noise(rng), noise(rng))).normalized());
    }
    const PoseRefinementResult r = RefinePose(s.T_G_C, noisy, s.points_G, all, options);
    const core::Vector6d xi = (s.T_G_C.Inverse() * r.T_G_C).Log();
    empirical += xi * xi.transpose() / trials;
    predicted = r.covariance;
  }
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(std::sqrt(empirical(i, i)), std::sqrt(predicted(i, i)), 0.15 * std::sqrt(predicted(i, i)))
        << "axis " << i;
  }
}

}  // namespace
}  // namespace longmap::loc
