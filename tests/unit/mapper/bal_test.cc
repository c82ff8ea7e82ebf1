// The BAL reader and solver (mapper/bal/): the camera model against hand-computed values, the
// reader against a hand-written file and malformed ones, and the solver on a synthetic problem
// whose optimum reprojects to zero.

#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "mapper/bal/bal_camera_model.h"
#include "mapper/bal/bal_problem.h"
#include "mapper/bal/bal_solver.h"

namespace longmap::bal {
namespace {

TEST(BalCameraModel, MatchesAHandComputedProjection) {
  // r = (0, 0, pi/2): R maps x to y. X = (1, 0, -4): R X = (0, 1, -4); + t (0.5, 0, -1) gives
  // P = (0.5, 1, -5); p = -P / P.z = (0.1, 0.2); |p|^2 = 0.05;
  // r(p) = 1 + 0.1 * 0.05 + 0.01 * 0.0025 = 1.005025; pixel = 500 * 1.005025 * (0.1, 0.2).
  const double camera[9] = {0, 0, M_PI / 2, 0.5, 0, -1, 500, 0.1, 0.01};
  const double point[3] = {1, 0, -4};
  double pixel[2];
  BalProject(camera, point, pixel);
  EXPECT_NEAR(pixel[0], 50.25125, 1e-9);
  EXPECT_NEAR(pixel[1], 100.5025, 1e-9);
}

TEST(BalProblem, ParsesTheBalLayout) {
  const std::string text =
      "2 1 2\n"
      "0 0 -1.5 2.25\n"
      "1 0 3e-1 4\n"
      "0.1\n0.2\n0.3\n1\n2\n3\n500\n-0.1\n0.01\n"
      "0\n0\n0\n0\n0\n0\n400 0 0\n"  // any whitespace between numbers
      "1.5\n-2\n-10\n";
  const core::Expected<BalProblem> problem = ParseBalProblem(text, "p.txt");
  ASSERT_TRUE(problem.ok()) << problem.status().ToString();
  ASSERT_EQ(problem->observations.size(), 2u);
  EXPECT_EQ(problem->observations[1].camera, 1);
  EXPECT_EQ(problem->observations[1].xy_px, Eigen::Vector2d(0.3, 4));
  EXPECT_EQ(problem->cameras[0][6], 500);
  EXPECT_EQ(problem->cameras[0][7], -0.1);
  EXPECT_EQ(problem->cameras[1][6], 400);
  EXPECT_EQ(problem->points[0][2], -10);
  const BalProblem again = ParseBalProblem(FormatBalProblem(*problem), "again.txt").value();
  EXPECT_EQ(again.cameras, problem->cameras);
  EXPECT_EQ(again.points, problem->points);
}

std::string ErrorOf(const std::string& text) {
  const core::Expected<BalProblem> problem = ParseBalProblem(text, "bad.txt");
  EXPECT_FALSE(problem.ok());
  return problem.ok() ? "" : problem.status().message();
}

TEST(BalProblem, RejectsMalformedFilesWithLineAndField) {
  const std::string camera = "0 0 0 0 0 0 1 0 0\n";
  EXPECT_EQ(ErrorOf("1 1 x\n"), "bad.txt:1: header num_observations: expected an integer, got 'x'");
  EXPECT_EQ(ErrorOf("1 -1 1\n"),
            "bad.txt:1: header num_points: expected a count in [0, 2^31), got -1");
  EXPECT_EQ(ErrorOf("1 1 1\n0 3 1 2\n"),
            "bad.txt:2: observation 0 point: 3 is out of range [0, 1)");
  EXPECT_EQ(ErrorOf("1 1 1\n0 0 1 y\n"),
            "bad.txt:2: observation 0 y: expected a finite number, got 'y'");
  EXPECT_EQ(ErrorOf("1 1 1\n0 0 1 2\n0 0 0\n0 0 0\nabc\n"),
            "bad.txt:5: camera 0 f: expected a finite number, got 'abc'");
  EXPECT_EQ(ErrorOf("1 1 1\n0 0 1 2\n" + camera + "1 2\n"),
            "bad.txt:5: point 0 z: the file ends here");
  EXPECT_EQ(ErrorOf("1 1 1\n0 0 1 2\n" + camera + "1 2 3\n4\n"),
            "bad.txt:5: unexpected text after the last point");
}

// 6 cameras on an arc looking at a cloud of 150 points (the camera looks down -z), noise-free
// observations, then perturbed cameras and points.
BalProblem SyntheticProblem(BalProblem* truth) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BalProblem problem;
  for (int c = 0; c < 6; ++c) {
    const double yaw = 0.15 * (c - 2.5);
    // Rotation about y by yaw; t places the cloud (around the origin) 8 m in front (-z).
    problem.cameras.push_back(
        {0.0, yaw, 0.0, 0.3 * u(rng), 0.3 * u(rng), -8.0, 600.0 + 20 * c, -0.05, 0.01});
  }
  for (int p = 0; p < 150; ++p) problem.points.push_back({2 * u(rng), 2 * u(rng), 2 * u(rng)});
  for (int c = 0; c < 6; ++c) {
    for (int p = 0; p < 150; ++p) {
      double pixel[2];
      BalProject(problem.cameras[c].data(), problem.points[p].data(), pixel);
      problem.observations.push_back({c, p, Eigen::Vector2d(pixel[0], pixel[1])});
    }
  }
  *truth = problem;
  for (auto& camera : problem.cameras) {
    for (int k = 0; k < 3; ++k) camera[k] += 0.01 * u(rng);
    for (int k = 3; k < 6; ++k) camera[k] += 0.05 * u(rng);
    camera[6] *= 1.0 + 0.02 * u(rng);
  }
  for (auto& point : problem.points) {
    for (double& x : point) x += 0.05 * u(rng);
  }
  return problem;
}

class BalSolver : public ::testing::TestWithParam<BalLinearSolver> {};

TEST_P(BalSolver, PerturbedSyntheticProblemConvergesToZeroReprojectionError) {
  BalProblem truth;
  BalProblem problem = SyntheticProblem(&truth);
  EXPECT_LT(BalCost(truth), 1e-20);
  BalSolverOptions options;
  options.linear_solver = GetParam();
  options.max_iterations = 100;
  options.function_tolerance = 1e-14;
  const core::Expected<BalSolveSummary> summary = SolveBalProblem(options, &problem);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_GT(summary->initial_cost, 1e3);
  EXPECT_NEAR(summary->final_cost, BalCost(problem), 1e-12);
  // 900 observations of 1800 residuals: at zero cost the rms error is below 1e-6 px.
  EXPECT_LT(summary->final_cost, /*max_cost_px2=*/0.5 * 1800 * 1e-12);
  EXPECT_GT(summary->iterations, 0);
}

INSTANTIATE_TEST_SUITE_P(LinearSolvers, BalSolver,
                         ::testing::Values(BalLinearSolver::kSparseSchur,
                                           BalLinearSolver::kIterativeSchur),
                         [](const auto& info) { return BalLinearSolverName(info.param); });

TEST(BalSolver, RejectsBadOptionsAndIndices) {
  BalProblem problem;
  problem.cameras.resize(1);
  problem.points.resize(1);
  problem.observations.push_back({0, 1, Eigen::Vector2d::Zero()});
  BalSolverOptions options;
  EXPECT_EQ(SolveBalProblem(options, &problem).status().message(),
            "observation 0: camera or point index out of range");
  options.num_threads = 0;
  EXPECT_EQ(SolveBalProblem(options, &problem).status().message(), "num_threads 0: expected >= 1");
}

}  // namespace
}  // namespace longmap::bal
