#include "mapper/bal/bal_solver.h"

#include <algorithm>
#include <chrono>
#include <ctime>

#include <ceres/ceres.h>

#include "mapper/bal/bal_camera_model.h"
#include "shared/core/log.h"
#include "shared/core/text.h"

namespace longmap::bal {

const char* BalLinearSolverName(BalLinearSolver solver) {
  return solver == BalLinearSolver::kSparseSchur ? "sparse_schur" : "iterative_schur";
}

core::Expected<BalLinearSolver> BalLinearSolverFromName(const std::string& name) {
  if (name == "sparse_schur") return BalLinearSolver::kSparseSchur;
  if (name == "iterative_schur") return BalLinearSolver::kIterativeSchur;
  return core::InvalidArgument("linear solver '" + name +
                               "': expected sparse_schur or iterative_schur");
}

core::Status BalSolverOptions::Validate() const {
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

namespace {

struct ReprojectionError {
  explicit ReprojectionError(const Eigen::Vector2d& observed) : observed_(observed) {}

  template <typename T>
  bool operator()(const T* camera, const T* point, T* residual) const {
    T pixel[2];
    BalProject(camera, point, pixel);
    residual[0] = pixel[0] - T(observed_.x());
    residual[1] = pixel[1] - T(observed_.y());
    return true;
  }

  Eigen::Vector2d observed_;
};

class LogIterations final : public ceres::IterationCallback {
 public:
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    LONGMAP_LOG_INFO("bal: iteration {} cost {:.6e} {} in {:.3f} s", s.iteration, s.cost,
                     s.step_is_successful ? "accepted" : "rejected", s.iteration_time_in_seconds);
    return ceres::SOLVER_CONTINUE;
  }
};

core::Status CheckIndices(const BalProblem& problem) {
  for (size_t k = 0; k < problem.observations.size(); ++k) {
    const BalObservation& o = problem.observations[k];
    if (o.camera < 0 || static_cast<size_t>(o.camera) >= problem.cameras.size() || o.point < 0 ||
        static_cast<size_t>(o.point) >= problem.points.size()) {
      return core::InvalidArgument("observation " + std::to_string(k) +
                                   ": camera or point index out of range");
    }
  }
  return core::Status::Ok();
}

}  // namespace

double BalCost(const BalProblem& problem) {
  double cost = 0.0;
  for (const BalObservation& o : problem.observations) {
    double pixel[2];
    BalProject(problem.cameras[static_cast<size_t>(o.camera)].data(),
               problem.points[static_cast<size_t>(o.point)].data(), pixel);
    cost += 0.5 * (Eigen::Vector2d(pixel[0], pixel[1]) - o.xy_px).squaredNorm();
  }
  return cost;
}

core::Expected<BalSolveSummary> SolveBalProblem(const BalSolverOptions& options,
                                                BalProblem* problem) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LONGMAP_RETURN_IF_ERROR(CheckIndices(*problem));
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  ceres::Problem ceres_problem;
  for (const BalObservation& o : problem->observations) {
    auto* cost =
        new ceres::AutoDiffCostFunction<ReprojectionError, 2, kCameraParameters, kPointParameters>(
            new ReprojectionError(o.xy_px));
    ceres_problem.AddResidualBlock(cost, nullptr,
                                   problem->cameras[static_cast<size_t>(o.camera)].data(),
                                   problem->points[static_cast<size_t>(o.point)].data());
  }
  // Schur: eliminate the points (group 0) first, leaving the reduced camera system.
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (auto& point : problem->points) {
    if (ceres_problem.HasParameterBlock(point.data())) ordering->AddElementToGroup(point.data(), 0);
  }
  for (auto& camera : problem->cameras) {
    if (ceres_problem.HasParameterBlock(camera.data())) {
      ordering->AddElementToGroup(camera.data(), 1);
    }
  }

  ceres::Solver::Options solver_options;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  if (options.linear_solver == BalLinearSolver::kSparseSchur) {
    solver_options.linear_solver_type = ceres::SPARSE_SCHUR;
  } else {
    solver_options.linear_solver_type = ceres::ITERATIVE_SCHUR;
    solver_options.preconditioner_type = ceres::SCHUR_JACOBI;
  }
  if (ordering->NumElements() > 0) solver_options.linear_solver_ordering = ordering;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.num_threads = options.num_threads;
  solver_options.logging_type = ceres::SILENT;
  LogIterations log_iterations;
  if (options.log_iterations) solver_options.callbacks.push_back(&log_iterations);

  BalSolveSummary summary;
  summary.initial_cost = BalCost(*problem);
  if (problem->observations.empty()) {
    summary.converged = true;
    summary.termination = "no observations";
    return summary;
  }
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &ceres_problem, &ceres_summary);
  summary.final_cost = BalCost(*problem);
  summary.iterations = std::max(0, static_cast<int>(ceres_summary.iterations.size()) - 1);
  summary.converged = ceres_summary.termination_type == ceres::CONVERGENCE;
  summary.termination = ceres_summary.message;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  return summary;
}

}  // namespace longmap::bal
