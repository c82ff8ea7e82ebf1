#pragma once

// What the mapper's Ceres solves (posegraph/optimizer, bal/bal_solver, optimization/) share: the
// validation of their common limits, the Levenberg-Marquardt set-up, the per-iteration log line,
// the iteration count of a summary and the wall and CPU clocks around a solve.

#include <chrono>
#include <ctime>
#include <string>
#include <utility>

#include <ceres/iteration_callback.h>
#include <ceres/solver.h>

#include "shared/core/status.h"

namespace longmap::solve {

// max_iterations >= 0, function_tolerance >= 0 (not NaN), num_threads >= 1; the message names the
// field and its value, e.g. "num_threads 0: expected >= 1".
core::Status ValidateSolveLimits(int max_iterations, double function_tolerance, int num_threads);

// Levenberg-Marquardt (trust region) with these limits and Ceres' own logging off (ours goes
// through core logging); the caller picks the linear solver.
ceres::Solver::Options LevenbergMarquardtOptions(int max_iterations, double function_tolerance,
                                                 int num_threads);

// "<label>: iteration <k> cost <c> step accepted|rejected in <s> s" on stderr per iteration.
class IterationLogger final : public ceres::IterationCallback {
 public:
  explicit IterationLogger(std::string label) : label_(std::move(label)) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override;

 private:
  std::string label_;
};

// Iterations that took a step: Ceres' summary.iterations[0] is the initial state.
int StepsTaken(const ceres::Solver::Summary& summary);

// Wall clock (steady) and process CPU time (all threads) since construction; the CPU time is the
// figure that stays comparable on a loaded machine.
class SolveClock {
 public:
  SolveClock() : wall_start_(std::chrono::steady_clock::now()), cpu_start_(std::clock()) {}
  double WallSeconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  }
  double CpuSeconds() const {
    return static_cast<double>(std::clock() - cpu_start_) / CLOCKS_PER_SEC;
  }

 private:
  std::chrono::steady_clock::time_point wall_start_;
  std::clock_t cpu_start_;
};

// Fills the fields every mapper solve summary has from Ceres' summary and the clock: iterations
// (StepsTaken), converged (Ceres' CONVERGENCE, not NO_CONVERGENCE or FAILURE), termination
// (Ceres' message), seconds (wall) and cpu_seconds.
template <typename SolveSummary>
void RecordOutcome(const ceres::Solver::Summary& ceres_summary, const SolveClock& clock,
                   SolveSummary* summary) {
  summary->iterations = StepsTaken(ceres_summary);
  summary->converged = ceres_summary.termination_type == ceres::CONVERGENCE;
  summary->termination = ceres_summary.message;
  summary->seconds = clock.WallSeconds();
  summary->cpu_seconds = clock.CpuSeconds();
}

}  // namespace longmap::solve
