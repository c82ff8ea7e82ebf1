#pragma once

// Nonlinear least squares on a pose graph with Ceres (Levenberg-Marquardt, sparse Cholesky),
// minimizing 0.5 sum r^T Omega r (residuals.h) with a robust treatment of the loop edges:
//   kNone        every edge at full weight.
//   kSwitchable  Sunderhauf & Protzel 2012 (factors.h): a switch s in [0, 1] per loop edge that
//                scales its residual, with the prior 0.5 (prior - s)^2 / switch_variance.
//   kCauchy      Ceres' CauchyLoss on the loop edges: rho(q) = c^2 log(1 + q / c^2) of the
//                whitened squared norm q = r^T Omega r, c = cauchy_scale.
// Odometry edges are never down-weighted: they are what the loops are judged against. The gauge
// (pose_graph.h GaugeVertices) is held constant.

#include <string>

#include "mapper/posegraph/pose_graph.h"
#include "shared/core/status.h"

namespace longmap::posegraph {

enum class RobustKernel { kNone, kSwitchable, kCauchy };
// "none", "switchable", "cauchy".
const char* RobustKernelName(RobustKernel kernel);
core::Expected<RobustKernel> RobustKernelFromName(const std::string& name);

struct PoseGraphOptimizerOptions {
  RobustKernel robust = RobustKernel::kNone;
  // Cauchy scale c, in units of the whitened residual norm sqrt(r^T Omega r) (1 = one sigma).
  double cauchy_scale = 1.0;
  // Levenberg-Marquardt iterations at most.
  int max_iterations = 100;
  // Stop when the relative cost decrease of a step is below this (Ceres function_tolerance).
  double function_tolerance = 1e-10;
  // Ceres threads for Jacobian evaluation and linear algebra.
  int num_threads = 1;
  // A line per iteration (cost, step time) on stderr through core logging.
  bool log_iterations = false;

  core::Status Validate() const;
};

struct PoseGraphSolveSummary {
  // 0.5 sum r^T Omega r over all edges at full weight, before and after (residuals.h).
  double initial_cost = 0.0;
  double final_cost = 0.0;
  // What Ceres minimized: with switches, 0.5 sum s^2 r^T Omega r + priors; with Cauchy, the
  // robustified loop terms.
  double initial_objective = 0.0;
  double final_objective = 0.0;
  int iterations = 0;        // Ceres iterations, successful and unsuccessful
  double seconds = 0.0;      // wall clock
  double cpu_seconds = 0.0;  // process CPU time (all threads): comparable on a loaded machine
  bool converged = false;    // Ceres reports CONVERGENCE (not NO_CONVERGENCE or FAILURE)
  std::string termination;   // Ceres' message
  size_t loop_edges = 0;
  // Loop edges with s < 0.5 after a switchable solve (0 otherwise).
  size_t loops_switched_off = 0;
};

// Optimizes the poses of `graph` in place (and the switch values of its loop edges with
// kSwitchable). Every vertex must have a pose (initialization.h). Fails, leaving the graph
// unchanged, on invalid options or an invalid graph.
core::Expected<PoseGraphSolveSummary> OptimizePoseGraph(const PoseGraphOptimizerOptions& options,
                                                        PoseGraph* graph);

}  // namespace longmap::posegraph
