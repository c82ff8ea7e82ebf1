#include "mapper/solve/ceres_solve.h"

#include <algorithm>

#include "shared/core/log.h"
#include "shared/core/text.h"

namespace longmap::solve {

core::Status ValidateSolveLimits(int max_iterations, double function_tolerance, int num_threads) {
  if (max_iterations < 0) {
    return core::InvalidArgument("max_iterations " + std::to_string(max_iterations) +
                                 ": expected >= 0");
  }
  if (!(function_tolerance >= 0.0)) {
    return core::InvalidArgument("function_tolerance " + core::FormatDouble(function_tolerance) +
                                 ": expected >= 0");
  }
  if (num_threads < 1) {
    return core::InvalidArgument("num_threads " + std::to_string(num_threads) + ": expected >= 1");
  }
  return core::Status::Ok();
}

ceres::Solver::Options LevenbergMarquardtOptions(int max_iterations, double function_tolerance,
                                                 int num_threads) {
  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = function_tolerance;
  options.num_threads = num_threads;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  return options;
}

ceres::CallbackReturnType IterationLogger::operator()(const ceres::IterationSummary& s) {
  LONGMAP_LOG_INFO("{}: iteration {} cost {:.6e} step {} in {:.3f} s", label_, s.iteration, s.cost,
                   s.step_is_successful ? "accepted" : "rejected", s.iteration_time_in_seconds);
  return ceres::SOLVER_CONTINUE;
}

int StepsTaken(const ceres::Solver::Summary& summary) {
  return std::max(0, static_cast<int>(summary.iterations.size()) - 1);
}

}  // namespace longmap::solve
