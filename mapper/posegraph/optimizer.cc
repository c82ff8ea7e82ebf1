#include "mapper/posegraph/optimizer.h"

#include <algorithm>
#include <memory>
#include <unordered_map>
#include <vector>

#include <ceres/ceres.h>

#include "mapper/solve/ceres_solve.h"
#include "mapper/posegraph/factors.h"
#include "mapper/posegraph/residuals.h"
#include "mapper/posegraph/se2.h"
#include "shared/core/text.h"
#include "shared/vio/pose_manifold.h"

namespace longmap::posegraph {

const char* RobustKernelName(RobustKernel kernel) {
  switch (kernel) {
    case RobustKernel::kNone:
      return "none";
    case RobustKernel::kSwitchable:
      return "switchable";
    case RobustKernel::kCauchy:
      return "cauchy";
  }
  return "?";
}

core::Expected<RobustKernel> RobustKernelFromName(const std::string& name) {
  if (name == "none") return RobustKernel::kNone;
  if (name == "switchable") return RobustKernel::kSwitchable;
  if (name == "cauchy") return RobustKernel::kCauchy;
  return core::InvalidArgument("robust kernel '" + name + "': expected none, switchable or cauchy");
}

core::Status PoseGraphOptimizerOptions::Validate() const {
  if (!(cauchy_scale > 0.0)) {
    return core::InvalidArgument("cauchy_scale " + core::FormatDouble(cauchy_scale) +
                                 ": expected > 0");
  }
  return solve::ValidateSolveLimits(max_iterations, function_tolerance, num_threads);
}

namespace {

// The Ceres problem's parameter storage: one block per vertex, one switch per loop edge.
struct Parameters {
  std::unordered_map<int64_t, std::vector<double>> poses;
  std::vector<double> switches;  // by edge index; unused for non-loop edges
};

std::vector<double> PoseParameters(const PoseGraph& graph, const core::SE3& T) {
  if (graph.dimension == GraphDimension::k2d) {
    const Eigen::Vector3d x = Pose2::FromSE3(T).Vector();
    return {x.x(), x.y(), x.z()};
  }
  const vio::PoseBlock b = vio::ToPoseBlock(T);
  return std::vector<double>(b.data(), b.data() + b.size());
}

core::SE3 PoseFromParameters(const PoseGraph& graph, const std::vector<double>& p) {
  if (graph.dimension == GraphDimension::k2d) {
    return Pose2::FromVector(Eigen::Vector3d(p[0], p[1], p[2])).ToSE3();
  }
  return vio::FromPoseBlock(p.data());
}

}  // namespace

core::Expected<PoseGraphSolveSummary> OptimizePoseGraph(const PoseGraphOptimizerOptions& options,
                                                        PoseGraph* graph) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LONGMAP_RETURN_IF_ERROR(ValidatePoseGraph(*graph));
  for (const auto& [id, vertex] : graph->vertices) {
    if (!vertex.has_pose) {
      return core::FailedPrecondition("vertex " + std::to_string(id) +
                                      " has no pose: initialize the graph first");
    }
  }
  const solve::SolveClock solve_clock;
  const bool is_3d = graph->dimension == GraphDimension::k3d;
  const bool switchable = options.robust == RobustKernel::kSwitchable;

  Parameters parameters;
  for (const auto& [id, vertex] : graph->vertices) {
    parameters.poses[id] = PoseParameters(*graph, vertex.T_W_V);
  }
  parameters.switches.assign(graph->edges.size(), 1.0);

  ceres::Problem::Options problem_options;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  vio::PoseManifold pose_manifold;
  for (auto& [id, block] : parameters.poses) {
    problem.AddParameterBlock(block.data(), static_cast<int>(block.size()),
                              is_3d ? &pose_manifold : nullptr);
  }
  for (size_t k = 0; k < graph->edges.size(); ++k) {
    const PoseGraphEdge& e = graph->edges[k];
    const bool switched = switchable && e.is_loop;
    ceres::CostFunction* factor = nullptr;
    if (is_3d) {
      factor =
          new RelativePoseFactor3d(e.T_from_to, SquareRootInformation(e.information), switched);
    } else {
      factor = new RelativePoseFactor2d(
          Pose2::FromSE3(e.T_from_to), SquareRootInformation(PlanarBlock(e.information)), switched);
    }
    ceres::LossFunction* loss = nullptr;
    if (options.robust == RobustKernel::kCauchy && e.is_loop) {
      loss = new ceres::CauchyLoss(options.cauchy_scale);
    }
    std::vector<double*> blocks = {parameters.poses[e.from].data(), parameters.poses[e.to].data()};
    if (switched) {
      double* s = &parameters.switches[k];
      *s = std::clamp(e.switch_prior, 0.0, 1.0);
      blocks.push_back(s);
      problem.AddResidualBlock(factor, loss, blocks);
      problem.AddResidualBlock(new SwitchPriorFactor(e.switch_prior, e.switch_variance), nullptr,
                               s);
      problem.SetParameterLowerBound(s, 0, 0.0);
      problem.SetParameterUpperBound(s, 0, 1.0);
    } else {
      problem.AddResidualBlock(factor, loss, blocks);
    }
  }
  for (const int64_t id : GaugeVertices(*graph)) {
    problem.SetParameterBlockConstant(parameters.poses[id].data());
  }

  ceres::Solver::Options solver_options = solve::LevenbergMarquardtOptions(
      options.max_iterations, options.function_tolerance, options.num_threads);
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.gradient_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-10;
  solve::IterationLogger log_iterations("posegraph");
  if (options.log_iterations) solver_options.callbacks.push_back(&log_iterations);

  PoseGraphSolveSummary summary;
  summary.initial_cost = PoseGraphCost(*graph);
  summary.loop_edges = graph->NumLoopEdges();
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &problem, &ceres_summary);

  for (auto& [id, vertex] : graph->vertices) {
    vertex.T_W_V = PoseFromParameters(*graph, parameters.poses[id]);
  }
  for (size_t k = 0; k < graph->edges.size(); ++k) {
    PoseGraphEdge& e = graph->edges[k];
    e.switch_value = switchable && e.is_loop ? parameters.switches[k] : 1.0;
    if (switchable && e.is_loop && e.switch_value < 0.5) ++summary.loops_switched_off;
  }
  summary.final_cost = PoseGraphCost(*graph);
  summary.initial_objective = ceres_summary.initial_cost;
  summary.final_objective = ceres_summary.final_cost;
  solve::RecordOutcome(ceres_summary, solve_clock, &summary);
  return summary;
}

}  // namespace longmap::posegraph
