// The pose-graph optimizer and its initializations (mapper/posegraph/optimizer.h,
// initialization.h) on synthetic 2D and 3D graphs whose truth is known: the optimum is found, the
// cost at it has the chi-square value the noise model predicts, switchable constraints survive
// 20% false loops that break the plain solve, and chordal initialization rescues a graph with
// large rotation drift.

#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "mapper/posegraph/initialization.h"
#include "mapper/posegraph/optimizer.h"
#include "mapper/posegraph/residuals.h"
#include "mapper/synthetic/synthetic_pose_graph.h"
#include "shared/eval/alignment.h"
#include "shared/eval/ate.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::posegraph {
namespace {

// Position RMSE (m) after the rigid alignment (Umeyama, no scale) of the estimate onto the truth.
double AteRmse(const PoseGraph& graph, const std::vector<core::SE3>& truth) {
  std::vector<Eigen::Vector3d> p_est, p_gt;
  for (const auto& [id, vertex] : graph.vertices) {
    p_est.push_back(vertex.T_W_V.t());
    p_gt.push_back(truth[static_cast<size_t>(id)].t());
  }
  const eval::Sim3Transform S = eval::AlignUmeyama(p_est, p_gt, /*with_scale=*/false).value();
  std::vector<Eigen::Vector3d> aligned;
  for (const Eigen::Vector3d& p : p_est) aligned.push_back(S * p);
  return eval::ComputeAte(p_gt, aligned).stats_m.rmse;
}

synthetic::SyntheticPoseGraph MakeGraph(GraphDimension dimension, int vertices, double false_fraction = 0.0,
                             uint64_t seed = 1) {
  synthetic::SyntheticPoseGraphOptions options;
  options.dimension = dimension;
  options.num_vertices = vertices;
  options.false_loop_fraction = false_fraction;
  options.seed = seed;
  if (dimension == GraphDimension::k2d) options.loop_probability = 0.5;
  return synthetic::MakeSyntheticPoseGraph(options).value();
}

PoseGraphSolveSummary Solve(PoseGraph* graph, RobustKernel robust, int max_iterations = 100) {
  PoseGraphOptimizerOptions options;
  options.robust = robust;
  options.max_iterations = max_iterations;
  const core::Expected<PoseGraphSolveSummary> summary = OptimizePoseGraph(options, graph);
  EXPECT_TRUE(summary.ok()) << summary.status().ToString();
  return summary.ok() ? *summary : PoseGraphSolveSummary{};
}

// Degrees of freedom of the cost at the optimum: residual entries minus free parameters.
double DegreesOfFreedom(const PoseGraph& graph) {
  const double dim = graph.dimension == GraphDimension::k2d ? 3.0 : 6.0;
  return dim * static_cast<double>(graph.edges.size()) -
         dim * static_cast<double>(graph.vertices.size() - 1);
}

class CleanGraph : public ::testing::TestWithParam<GraphDimension> {};

TEST_P(CleanGraph, OdometryStartReachesTheOptimumWithTheExpectedChiSquare) {
  synthetic::SyntheticPoseGraph synthetic = MakeGraph(GetParam(), 600);
  PoseGraph& graph = synthetic.graph;
  const double initial_ate_m = AteRmse(graph, synthetic.truth);
  const PoseGraphSolveSummary summary = Solve(&graph, RobustKernel::kNone);
  EXPECT_TRUE(summary.converged) << summary.termination;
  EXPECT_NEAR(summary.final_cost, PoseGraphCost(graph), 1e-9 * summary.final_cost);
  EXPECT_NEAR(summary.final_objective, summary.final_cost, 1e-6 * summary.final_cost);
  const double ate_m = AteRmse(graph, synthetic.truth);
  // The estimate is a noisy sample around the truth: 2 F* ~ chi2(dof), mean dof, std sqrt(2 dof).
  const double dof = DegreesOfFreedom(graph);
  EXPECT_NEAR(2.0 * summary.final_cost, dof, /*five_sigma=*/5.0 * std::sqrt(2.0 * dof));
  EXPECT_LT(ate_m, /*max_fraction_of_initial=*/0.5 * initial_ate_m);
  EXPECT_LT(ate_m, /*max_ate_m=*/0.15);

  // The same solve started at the truth lands on the same minimum: the one found is the optimum.
  PoseGraph from_truth = graph;
  for (auto& [id, vertex] : from_truth.vertices) vertex.T_W_V = synthetic.truth[id];
  const PoseGraphSolveSummary truth_summary = Solve(&from_truth, RobustKernel::kNone);
  EXPECT_NEAR(truth_summary.final_cost, summary.final_cost, 1e-6 * summary.final_cost);
  for (const auto& [id, vertex] : graph.vertices) {
    ASSERT_TRUE(testing::PosesNear(vertex.T_W_V, from_truth.Pose(id), 1e-4, 1e-5)) << id;
  }
}

INSTANTIATE_TEST_SUITE_P(Dimensions, CleanGraph,
                         ::testing::Values(GraphDimension::k2d, GraphDimension::k3d),
                         [](const auto& info) { return GraphDimensionName(info.param); });

class FalseLoops : public ::testing::TestWithParam<GraphDimension> {};

TEST_P(FalseLoops, SwitchableConstraintsKeepTheCleanAccuracyWhereThePlainSolveBreaks) {
  constexpr int kVertices = 400;
  synthetic::SyntheticPoseGraph clean = MakeGraph(GetParam(), kVertices, 0.0, 2);
  Solve(&clean.graph, RobustKernel::kNone);
  const double clean_ate_m = AteRmse(clean.graph, clean.truth);

  // The same graph (same seed: same truth, odometry and true loops) plus 20% false loops.
  const synthetic::SyntheticPoseGraph corrupted = MakeGraph(GetParam(), kVertices, /*false_fraction=*/0.2, 2);
  ASSERT_EQ(corrupted.true_loops, clean.true_loops);
  ASSERT_GT(corrupted.false_loops, 30u);
  PoseGraph plain = corrupted.graph;
  Solve(&plain, RobustKernel::kNone, /*max_iterations=*/30);  // enough to see it break
  const double plain_ate_m = AteRmse(plain, corrupted.truth);

  PoseGraph switchable = corrupted.graph;
  const PoseGraphSolveSummary summary = Solve(&switchable, RobustKernel::kSwitchable);
  const double switchable_ate_m = AteRmse(switchable, corrupted.truth);

  PoseGraph cauchy = corrupted.graph;
  Solve(&cauchy, RobustKernel::kCauchy);
  const double cauchy_ate_m = AteRmse(cauchy, corrupted.truth);
  std::printf(
      "%s ATE: clean %.4f m; with false loops: plain %.4f m, switchable %.4f m, "
      "cauchy %.4f m\n",
      GraphDimensionName(GetParam()), clean_ate_m, plain_ate_m, switchable_ate_m, cauchy_ate_m);

  EXPECT_GT(plain_ate_m, /*visibly_broken=*/10.0 * clean_ate_m);
  EXPECT_LE(switchable_ate_m, /*within_5_percent=*/1.05 * clean_ate_m);
  // Cauchy also survives, less accurately: it never fully ignores a loop (measured 1.2-1.5x).
  EXPECT_LE(cauchy_ate_m, /*max_ratio_to_clean=*/2.0 * clean_ate_m);
  size_t false_off = 0, true_on = 0, true_loops = 0;
  for (size_t k = 0; k < switchable.edges.size(); ++k) {
    const PoseGraphEdge& e = switchable.edges[k];
    if (!e.is_loop) continue;
    if (corrupted.is_false_loop[k]) {
      false_off += e.switch_value < 0.5;
    } else {
      ++true_loops;
      true_on += e.switch_value >= 0.5;
    }
  }
  EXPECT_EQ(false_off, corrupted.false_loops);
  EXPECT_EQ(true_on, true_loops);
  EXPECT_EQ(summary.loops_switched_off, corrupted.false_loops);
}

INSTANTIATE_TEST_SUITE_P(Dimensions, FalseLoops,
                         ::testing::Values(GraphDimension::k2d, GraphDimension::k3d),
                         [](const auto& info) { return GraphDimensionName(info.param); });

// Large rotation drift: 0.2 rad per step of odometry rotation noise.
synthetic::SyntheticPoseGraph HardGraph(GraphDimension dimension) {
  synthetic::SyntheticPoseGraphOptions options;
  options.dimension = dimension;
  options.num_vertices = 400;
  options.rotation_sigma_rad = 0.2;
  options.translation_sigma_m = 0.05;
  options.seed = 3;
  if (dimension == GraphDimension::k2d) options.loop_probability = 0.5;
  return synthetic::MakeSyntheticPoseGraph(options).value();
}

// The global optimum, as far as a test can know it: the minimum reached from the truth.
double OptimumFromTruth(const synthetic::SyntheticPoseGraph& synthetic) {
  PoseGraph graph = synthetic.graph;
  for (auto& [id, vertex] : graph.vertices) vertex.T_W_V = synthetic.truth[id];
  return Solve(&graph, RobustKernel::kNone).final_cost;
}

TEST(ChordalInitialization, NoiseFreeGraphIsRecoveredExactly) {
  for (const GraphDimension dimension : {GraphDimension::k2d, GraphDimension::k3d}) {
    synthetic::SyntheticPoseGraphOptions options;
    options.dimension = dimension;
    options.num_vertices = 200;
    synthetic::SyntheticPoseGraph synthetic = synthetic::MakeSyntheticPoseGraph(options).value();
    for (size_t k = 0; k < synthetic.graph.edges.size(); ++k) {  // exact measurements
      PoseGraphEdge& e = synthetic.graph.edges[k];
      e.T_from_to = synthetic.truth[e.from].Inverse() * synthetic.truth[e.to];
    }
    for (const InitMethod method : {InitMethod::kChordal, InitMethod::kOdometry}) {
      PoseGraph graph = synthetic.graph;
      for (auto& [id, vertex] : graph.vertices) vertex.has_pose = id == 0;  // only the gauge
      ASSERT_TRUE(InitializePoseGraph(method, &graph).ok());
      for (const auto& [id, vertex] : graph.vertices) {
        ASSERT_TRUE(testing::PosesNear(vertex.T_W_V, synthetic.truth[id], 1e-8, 1e-9))
            << GraphDimensionName(dimension) << " " << InitMethodName(method) << " vertex " << id;
      }
    }
  }
}

TEST(ChordalInitialization, GetsA2dGraphWithLargeRotationDriftToTheOptimumWhereOdometryDoesNot) {
  const synthetic::SyntheticPoseGraph synthetic = HardGraph(GraphDimension::k2d);
  const double optimum = OptimumFromTruth(synthetic);
  PoseGraph odometry = synthetic.graph, chordal = synthetic.graph;
  ASSERT_TRUE(InitializePoseGraph(InitMethod::kOdometry, &odometry).ok());
  ASSERT_TRUE(InitializePoseGraph(InitMethod::kChordal, &chordal).ok());
  const double odometry_cost = Solve(&odometry, RobustKernel::kNone).final_cost;
  const double chordal_cost = Solve(&chordal, RobustKernel::kNone).final_cost;
  EXPECT_NEAR(chordal_cost, optimum, 1e-6 * optimum);
  EXPECT_GT(odometry_cost, /*stuck_in_a_local_minimum=*/2.0 * optimum);  // measured ~10x
  EXPECT_LT(AteRmse(chordal, synthetic.truth), /*max_ate_m=*/0.3);
  EXPECT_GT(AteRmse(odometry, synthetic.truth), 1.0);
}

TEST(ChordalInitialization, Starts3dSphereWithLargeRotationDriftNearTheOptimum) {
  // On the densely looped sphere both starts converge; chordal starts ~300x closer (cost) and
  // needs fewer iterations.
  const synthetic::SyntheticPoseGraph synthetic = HardGraph(GraphDimension::k3d);
  const double optimum = OptimumFromTruth(synthetic);
  PoseGraph odometry = synthetic.graph, chordal = synthetic.graph;
  ASSERT_TRUE(InitializePoseGraph(InitMethod::kOdometry, &odometry).ok());
  ASSERT_TRUE(InitializePoseGraph(InitMethod::kChordal, &chordal).ok());
  EXPECT_LT(PoseGraphCost(chordal), /*much_closer=*/0.01 * PoseGraphCost(odometry));
  EXPECT_LT(AteRmse(chordal, synthetic.truth), 0.1 * AteRmse(odometry, synthetic.truth));
  const PoseGraphSolveSummary from_odometry = Solve(&odometry, RobustKernel::kNone);
  const PoseGraphSolveSummary from_chordal = Solve(&chordal, RobustKernel::kNone);
  EXPECT_NEAR(from_chordal.final_cost, optimum, 1e-6 * optimum);
  EXPECT_LT(from_chordal.iterations, from_odometry.iterations);
}

TEST(Initialization, FileNeedsEveryPoseAndOdometryNeedsAChain) {
  synthetic::SyntheticPoseGraphOptions options;
  options.num_vertices = 20;
  PoseGraph graph = synthetic::MakeSyntheticPoseGraph(options).value().graph;
  graph.vertices.at(7).has_pose = false;
  EXPECT_EQ(InitializePoseGraph(InitMethod::kFile, &graph).message(),
            "file initialization: vertex 7 has no pose (no VERTEX line); use odometry or chordal");
  // Cut the chain between 9 and 10: 10.. is reachable only through loops.
  std::erase_if(graph.edges, [](const PoseGraphEdge& e) { return e.from == 9 && e.to == 10; });
  const PoseGraph before = graph;
  const core::Status status = InitializePoseGraph(InitMethod::kOdometry, &graph);
  EXPECT_EQ(status.message(),
            "odometry initialization: no chain of odometry (non-loop) edges reaches vertex 10 "
            "from a gauge vertex");
  EXPECT_FALSE(graph.vertices.at(7).has_pose);                          // unchanged on failure
  EXPECT_TRUE(InitializePoseGraph(InitMethod::kChordal, &graph).ok());  // loops connect it
}

TEST(Optimizer, HoldsFixedVerticesAndRejectsBadOptions) {
  synthetic::SyntheticPoseGraph synthetic = MakeGraph(GraphDimension::k3d, 100);
  PoseGraph& graph = synthetic.graph;
  graph.vertices.at(0).fixed = true;
  graph.vertices.at(50).fixed = true;
  const core::SE3 fixed_pose = graph.Pose(50);
  Solve(&graph, RobustKernel::kNone);
  EXPECT_TRUE(testing::PosesNear(graph.Pose(50), fixed_pose, 0.0, 0.0));
  PoseGraphOptimizerOptions options;
  options.cauchy_scale = 0.0;
  EXPECT_EQ(OptimizePoseGraph(options, &graph).status().message(), "cauchy_scale 0: expected > 0");
  options = {};
  graph.vertices.at(3).has_pose = false;
  EXPECT_EQ(OptimizePoseGraph(options, &graph).status().message(),
            "vertex 3 has no pose: initialize the graph first");
}

}  // namespace
}  // namespace longmap::posegraph
