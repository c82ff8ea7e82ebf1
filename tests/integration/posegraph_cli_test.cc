// `longmap posegraph` and `longmap bal` end to end: the built binary (LONGMAP_BIN_DIR) on graphs
// and problems written in the test with the library, the truth known by construction.

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mapper/bal/bal_camera_model.h"
#include "mapper/bal/bal_problem.h"
#include "mapper/bal/bal_solver.h"
#include "mapper/posegraph/g2o_io.h"
#include "mapper/posegraph/residuals.h"
#include "mapper/synthetic/synthetic_pose_graph.h"
#include "shared/core/atomic_file.h"
#include "tests/testing/cli_test.h"

namespace longmap {
namespace {

using testing::RunResult;

class PosegraphCliTest : public testing::CliTest {
 protected:
  synthetic::SyntheticPoseGraph WriteGraph(const std::string& name,
                                           posegraph::GraphDimension dimension,
                                           double false_loops = 0.0) {
    synthetic::SyntheticPoseGraphOptions options;
    options.dimension = dimension;
    options.num_vertices = 300;
    options.false_loop_fraction = false_loops;
    if (dimension == posegraph::GraphDimension::k2d) options.loop_probability = 0.5;
    synthetic::SyntheticPoseGraph synthetic = synthetic::MakeSyntheticPoseGraph(options).value();
    EXPECT_TRUE(posegraph::WriteG2o(synthetic.graph, Path(name)).ok());
    return synthetic;
  }
};

// Position RMSE without alignment: vertex 0 is the gauge, held at its true pose.
double UnalignedRmse(const posegraph::PoseGraph& graph, const std::vector<core::SE3>& truth) {
  double sum = 0.0;
  for (const auto& [id, vertex] : graph.vertices) {
    sum += (vertex.T_W_V.t() - truth[static_cast<size_t>(id)].t()).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(graph.vertices.size()));
}

TEST_F(PosegraphCliTest, Optimizes3dFileAndReportsTheCostOfTheWrittenGraph) {
  const synthetic::SyntheticPoseGraph synthetic =
      WriteGraph("in.g2o", posegraph::GraphDimension::k3d);
  const RunResult run = Run("posegraph " + Path("in.g2o") + " -o " + Path("out.g2o") + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = LastJsonLine(run.out);
  EXPECT_EQ(j["dimension"], "3d");
  EXPECT_EQ(j["vertices"], 300);
  EXPECT_EQ(j["edges"], synthetic.graph.edges.size());
  EXPECT_EQ(j["loop_edges"], synthetic.true_loops);
  EXPECT_EQ(j["init"], "file");  // every vertex has a VERTEX line
  EXPECT_TRUE(j["converged"].get<bool>());
  EXPECT_GT(j["iterations"].get<int>(), 0);
  EXPECT_GE(j["seconds"].get<double>(), 0.0);
  EXPECT_NEAR(j["initial_cost"].get<double>(), posegraph::PoseGraphCost(synthetic.graph),
              1e-9 * j["initial_cost"].get<double>());

  const posegraph::PoseGraph out = posegraph::ReadG2o(Path("out.g2o")).value();
  const double final_cost = j["final_cost"].get<double>();
  EXPECT_LT(final_cost, 0.1 * j["initial_cost"].get<double>());
  EXPECT_NEAR(posegraph::PoseGraphCost(out), final_cost, 1e-6 * final_cost);
  const double out_ate_m = UnalignedRmse(out, synthetic.truth);
  EXPECT_LT(out_ate_m, /*max_ate_m=*/0.2);
  EXPECT_GT(UnalignedRmse(synthetic.graph, synthetic.truth), 3.0 * out_ate_m);  // drifted input
}

TEST_F(PosegraphCliTest, SwitchableSolveOf2dFileSwitchesOffItsFalseLoops) {
  const synthetic::SyntheticPoseGraph synthetic =
      WriteGraph("in.g2o", posegraph::GraphDimension::k2d, /*false_loops=*/0.2);
  const RunResult run = Run("posegraph " + Path("in.g2o") + " -o " + Path("out.g2o") +
                            " --robust switchable --init odometry --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = LastJsonLine(run.out);
  EXPECT_EQ(j["dimension"], "2d");
  EXPECT_EQ(j["robust"], "switchable");
  EXPECT_EQ(j["loops_switched_off"], synthetic.false_loops);
  EXPECT_LT(UnalignedRmse(posegraph::ReadG2o(Path("out.g2o")).value(), synthetic.truth), 0.2);
}

TEST_F(PosegraphCliTest, EdgesOnlyFileIsInitializedFromOdometryOrChordal) {
  const synthetic::SyntheticPoseGraph synthetic =
      WriteGraph("full.g2o", posegraph::GraphDimension::k3d);
  std::string edges_only;
  for (const posegraph::PoseGraphEdge& e : synthetic.graph.edges) {
    posegraph::PoseGraph one;
    one.edges.push_back(e);
    one.vertices[e.from];
    one.vertices[e.to];
    edges_only += posegraph::FormatG2o(one);
  }
  ASSERT_TRUE(core::WriteFileAtomically(Path("edges.g2o"), edges_only).ok());
  for (const std::string init : {"auto", "chordal"}) {
    const RunResult run = Run("posegraph " + Path("edges.g2o") + " -o " + Path("out.g2o") +
                              " --init " + init + " --json");
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const nlohmann::json j = LastJsonLine(run.out);
    EXPECT_EQ(j["init"], init == "auto" ? "odometry" : "chordal");
    // Vertex 0 without a VERTEX line is held at the identity: map the result by its true pose.
    posegraph::PoseGraph out = posegraph::ReadG2o(Path("out.g2o")).value();
    for (auto& [id, vertex] : out.vertices) vertex.T_W_V = synthetic.truth[0] * vertex.T_W_V;
    EXPECT_LT(UnalignedRmse(out, synthetic.truth), 0.2);
  }
  const RunResult run =
      Run("posegraph " + Path("edges.g2o") + " -o " + Path("out.g2o") + " --init file");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find("file initialization: vertex 0 has no pose"), std::string::npos)
      << run.err;
}

TEST_F(PosegraphCliTest, MalformedFileFailsNamingFileAndLine) {
  ASSERT_TRUE(
      core::WriteFileAtomically(Path("bad.g2o"), "VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0\n")
          .ok());
  const RunResult run = Run("posegraph " + Path("bad.g2o") + " -o " + Path("out.g2o"));
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(Path("bad.g2o") + ":2: EDGE_SE2: expected 11 fields after the tag, got 8"),
            std::string::npos)
      << run.err;
  EXPECT_FALSE(std::filesystem::exists(Path("out.g2o")));
}

TEST_F(PosegraphCliTest, HelpStatesTheResidualAndTheCost) {
  const RunResult run = Run("posegraph --help");
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("r = Log(Z_ij^-1 * T_i^-1 * T_j)"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("F = 0.5 * sum over all edges of r^T Omega r"), std::string::npos);
}

TEST_F(PosegraphCliTest, SyntheticGraphReportsAteAgainstItsTruth) {
  const RunResult run =
      Run("posegraph --synthetic 2d --vertices 300 --false-loops 0.2 --robust switchable --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = LastJsonLine(run.out);
  EXPECT_LT(j["ate_rmse_m"].get<double>(), 0.2);
  EXPECT_GT(j["initial_ate_rmse_m"].get<double>(), j["ate_rmse_m"].get<double>());
  EXPECT_EQ(j["false_loops_switched_off"], j["false_loops"]);
}

TEST_F(PosegraphCliTest, BalSolvesASyntheticProblemToZeroCost) {
  // 4 cameras around 60 points, observations from the true parameters, then perturbed starts.
  bal::BalProblem problem;
  for (int c = 0; c < 4; ++c) {
    problem.cameras.push_back({0.0, 0.2 * c - 0.3, 0.05 * c, 0.1 * c, -0.1, -6.0, 500.0, 0.0, 0.0});
  }
  for (int p = 0; p < 60; ++p) {
    problem.points.push_back({std::sin(p * 1.3), std::cos(p * 0.7), 0.5 * std::sin(p * 2.1)});
  }
  for (int c = 0; c < 4; ++c) {
    for (int p = 0; p < 60; ++p) {
      double pixel[2];
      bal::BalProject(problem.cameras[c].data(), problem.points[p].data(), pixel);
      problem.observations.push_back({c, p, Eigen::Vector2d(pixel[0], pixel[1])});
    }
  }
  for (auto& point : problem.points) point[0] += 0.05;
  problem.cameras[2][3] += 0.1;
  ASSERT_TRUE(bal::WriteBalProblem(problem, Path("problem.txt")).ok());
  const RunResult run = Run("bal " + Path("problem.txt") + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = LastJsonLine(run.out);
  EXPECT_EQ(j["cameras"], 4);
  EXPECT_EQ(j["points"], 60);
  EXPECT_EQ(j["observations"], 240);
  EXPECT_NEAR(j["initial_cost"].get<double>(), bal::BalCost(problem), 1e-9);
  EXPECT_LT(j["final_cost"].get<double>(), /*max_cost_px2=*/1e-8);
  EXPECT_GT(j["iterations"].get<int>(), 0);
  EXPECT_GE(j["seconds"].get<double>(), 0.0);

  ASSERT_TRUE(core::WriteFileAtomically(Path("bad.txt"), "1 1 1\n0 5 1 2\n").ok());
  const RunResult bad = Run("bal " + Path("bad.txt"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find(Path("bad.txt") + ":2: observation 0 point: 5 is out of range [0, 1)"),
            std::string::npos)
      << bad.err;
}

}  // namespace
}  // namespace longmap
