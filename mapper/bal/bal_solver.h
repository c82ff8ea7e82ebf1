#pragma once

// Bundle adjustment of a BAL problem with Ceres: one 2-residual block per observation,
// r = BalProject(camera, point) - observed (bal_camera_model.h), cost = 0.5 sum |r|^2 (pixels^2),
// Levenberg-Marquardt with the Schur complement over the points (points eliminated first:
// ParameterBlockOrdering group 0 = points, group 1 = cameras).
//
// Jacobians by Ceres autodiff: the model is 20 lines of templated arithmetic with Jets of size
// 12, which costs about what hand-written derivatives of the Rodrigues rotation and the
// distortion would, and cannot disagree with the model it differentiates.

#include <string>

#include "mapper/bal/bal_problem.h"
#include "shared/core/status.h"

namespace longmap::bal {

enum class BalLinearSolver { kSparseSchur, kIterativeSchur };
// "sparse_schur", "iterative_schur".
const char* BalLinearSolverName(BalLinearSolver solver);
core::Expected<BalLinearSolver> BalLinearSolverFromName(const std::string& name);

struct BalSolverOptions {
  // SPARSE_SCHUR (exact reduced camera system) or ITERATIVE_SCHUR (PCG with SCHUR_JACOBI).
  BalLinearSolver linear_solver = BalLinearSolver::kSparseSchur;
  int max_iterations = 50;
  // Relative cost decrease below which a step ends the solve (Ceres function_tolerance).
  double function_tolerance = 1e-8;
  int num_threads = 1;
  bool log_iterations = false;  // a line per iteration on stderr

  core::Status Validate() const;
};

struct BalSolveSummary {
  double initial_cost = 0.0;  // 0.5 sum |r|^2, px^2
  double final_cost = 0.0;
  int iterations = 0;
  double seconds = 0.0;      // wall clock
  double cpu_seconds = 0.0;  // process CPU time (all threads)
  bool converged = false;
  std::string termination;
};

// 0.5 sum |BalProject(camera, point) - observed|^2 at the problem's current parameters.
double BalCost(const BalProblem& problem);

// Optimizes cameras and points in place. Fails, unchanged, on invalid options or a problem with
// an index out of range.
core::Expected<BalSolveSummary> SolveBalProblem(const BalSolverOptions& options,
                                                BalProblem* problem);

}  // namespace longmap::bal
