// mapper/solve/ceres_solve.h: the limits' validation messages, the iteration count and outcome
// taken from a Ceres summary, and a one-parameter solve with the shared Levenberg-Marquardt set-up
// that must land on the known minimum.

#include "mapper/solve/ceres_solve.h"

#include <cmath>
#include <limits>
#include <string>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

namespace longmap::solve {
namespace {

TEST(ValidateSolveLimits, NamesTheFieldAndItsValue) {
  EXPECT_TRUE(ValidateSolveLimits(0, 0.0, 1).ok());
  EXPECT_EQ(ValidateSolveLimits(-1, 1e-8, 1).message(), "max_iterations -1: expected >= 0");
  EXPECT_EQ(ValidateSolveLimits(10, -1e-3, 1).message(),
            "function_tolerance -0.001: expected >= 0");
  EXPECT_EQ(ValidateSolveLimits(10, std::numeric_limits<double>::quiet_NaN(), 1).message(),
            "function_tolerance nan: expected >= 0");
  EXPECT_EQ(ValidateSolveLimits(10, 1e-8, 0).message(), "num_threads 0: expected >= 1");
}

TEST(RecordOutcome, CopiesCeresOutcomeAndCountsOnlyTheSteps) {
  struct Summary {
    int iterations = -1;
    bool converged = false;
    std::string termination;
    double seconds = -1.0;
    double cpu_seconds = -1.0;
  };
  ceres::Solver::Summary ceres_summary;
  EXPECT_EQ(StepsTaken(ceres_summary), 0);  // no iteration at all
  ceres_summary.iterations.resize(4);       // the initial state and three steps
  ceres_summary.termination_type = ceres::CONVERGENCE;
  ceres_summary.message = "Function tolerance reached.";
  const SolveClock clock;
  Summary summary;
  RecordOutcome(ceres_summary, clock, &summary);
  EXPECT_EQ(summary.iterations, 3);
  EXPECT_TRUE(summary.converged);
  EXPECT_EQ(summary.termination, "Function tolerance reached.");
  EXPECT_GE(summary.seconds, 0.0);
  EXPECT_GE(summary.cpu_seconds, 0.0);
  ceres_summary.termination_type = ceres::NO_CONVERGENCE;
  RecordOutcome(ceres_summary, clock, &summary);
  EXPECT_FALSE(summary.converged);
}

// r(x) = x - 3: the minimum of 0.5 r^2 is x = 3, cost 0.
struct OffsetResidual {
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = x[0] - T(3.0);
    return true;
  }
};

TEST(LevenbergMarquardtOptions, SolvesToTheKnownMinimumWithTheIterationLogger) {
  double x = -5.0;
  ceres::Problem problem;
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<OffsetResidual, 1, 1>(new OffsetResidual), nullptr, &x);
  ceres::Solver::Options options = LevenbergMarquardtOptions(20, 1e-12, 1);
  EXPECT_EQ(options.trust_region_strategy_type, ceres::LEVENBERG_MARQUARDT);
  EXPECT_EQ(options.max_num_iterations, 20);
  EXPECT_EQ(options.logging_type, ceres::SILENT);
  options.linear_solver_type = ceres::DENSE_QR;
  IterationLogger logger("test");
  options.callbacks.push_back(&logger);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  // LM's damping leaves ~3e-8 when Ceres' default parameter and gradient tolerances stop it.
  EXPECT_NEAR(x, 3.0, /*max_error=*/1e-6);
  EXPECT_NEAR(summary.initial_cost, 0.5 * 8.0 * 8.0, 1e-12);
  EXPECT_GT(StepsTaken(summary), 0);
  EXPECT_EQ(StepsTaken(summary), static_cast<int>(summary.iterations.size()) - 1);
}

}  // namespace
}  // namespace longmap::solve
