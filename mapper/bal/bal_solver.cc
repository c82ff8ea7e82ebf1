#include "mapper/bal/bal_solver.h"

#include <memory>
#include <string>

#include <ceres/ceres.h>

#include "mapper/bal/bal_camera_model.h"
#include "mapper/solve/ceres_solve.h"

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
  return solve::ValidateSolveLimits(max_iterations, function_tolerance, num_threads);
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
  const solve::SolveClock solve_clock;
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

  ceres::Solver::Options solver_options = solve::LevenbergMarquardtOptions(
      options.max_iterations, options.function_tolerance, options.num_threads);
  if (options.linear_solver == BalLinearSolver::kSparseSchur) {
    solver_options.linear_solver_type = ceres::SPARSE_SCHUR;
  } else {
    solver_options.linear_solver_type = ceres::ITERATIVE_SCHUR;
    solver_options.preconditioner_type = ceres::SCHUR_JACOBI;
  }
  if (ordering->NumElements() > 0) solver_options.linear_solver_ordering = ordering;
  solve::IterationLogger log_iterations("bal");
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
  solve::RecordOutcome(ceres_summary, solve_clock, &summary);
  return summary;
}

}  // namespace longmap::bal
