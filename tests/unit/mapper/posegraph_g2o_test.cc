// g2o reading and writing (mapper/posegraph/g2o_io.h): hand-computed values, exact round trips of
// synthetic graphs, and the exact message for each kind of malformed line.

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "mapper/posegraph/g2o_io.h"
#include "mapper/posegraph/se2.h"
#include "mapper/synthetic/synthetic_pose_graph.h"
#include "shared/core/so3.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::posegraph {
namespace {

using testing::PosesNear;

TEST(G2o, Reads3dVerticesEdgesAndConvertsTheQuaternionInformation) {
  const std::string text =
      "# a comment line\n"
      "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n"
      "VERTEX_SE3:QUAT 1 1 2 3 0 0 0.7071067811865476 0.7071067811865476  # trailing comment\n"
      "\n"
      "EDGE_SE3:QUAT 0 1 1 2 3 0 0 0 2  1 0 0 0 0 0  2 0 0 0 0  3 0 0 0  4 0 0  5 0  6\n"
      "EDGE_SE3:QUAT 0 7 0 0 0 0 0 0 1  1 0 0 0.5 0 0  1 0 0 0 0  1 0 0 0  1 0 0  1 0  1\n"
      "FIX 0\n";
  const core::Expected<PoseGraph> graph = ParseG2o(text, "graph.g2o");
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  EXPECT_EQ(graph->dimension, GraphDimension::k3d);
  ASSERT_EQ(graph->vertices.size(), 3u);  // 7 is known from its edge only
  EXPECT_FALSE(graph->vertices.at(7).has_pose);
  EXPECT_TRUE(graph->vertices.at(0).fixed);
  EXPECT_TRUE(PosesNear(graph->Pose(1),
                        core::SE3(core::ExpSO3(Eigen::Vector3d(0, 0, M_PI / 2)), {1, 2, 3}), 1e-12,
                        1e-12));
  ASSERT_EQ(graph->edges.size(), 2u);
  const PoseGraphEdge& e = graph->edges[0];
  EXPECT_FALSE(e.is_loop);
  EXPECT_TRUE(graph->edges[1].is_loop);  // 0 -> 7 is not consecutive
  // Unnormalized (0, 0, 0, 2) is the identity rotation.
  EXPECT_TRUE(
      PosesNear(e.T_from_to, core::SE3(Eigen::Quaterniond::Identity(), {1, 2, 3}), 1e-12, 1e-12));
  // diag(1..6) over [t; q_xyz] is diag(1, 2, 3, 4/4, 5/4, 6/4) over [rho; phi].
  core::Vector6d expected;
  expected << 1, 2, 3, 1, 1.25, 1.5;
  EXPECT_EQ(e.information, core::Matrix6d(expected.asDiagonal()));
  // A translation-rotation cross term is halved.
  EXPECT_EQ(graph->edges[1].information(0, 3), 0.25);
  EXPECT_EQ(graph->edges[1].information(3, 0), 0.25);
}

TEST(G2o, Reads2dInformationIntoThePlanarBlock) {
  const std::string text =
      "VERTEX_SE2 0 1 2 0.5\n"
      "VERTEX_SE2 1 2 2 -3.5\n"  // wrapped to -3.5 + 2 pi
      "EDGE_SE2 0 1 1 0 -4 11 12 13 22 23 33\n";
  const core::Expected<PoseGraph> graph = ParseG2o(text, "graph.g2o");
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  EXPECT_EQ(graph->dimension, GraphDimension::k2d);
  const Pose2 p1 = Pose2::FromSE3(graph->Pose(1));
  EXPECT_NEAR(p1.theta_rad, -3.5 + 2 * M_PI, 1e-12);
  EXPECT_NEAR(p1.t.x(), 2.0, 1e-15);
  const core::Matrix6d& I = graph->edges[0].information;
  EXPECT_EQ(I(0, 0), 11);
  EXPECT_EQ(I(0, 1), 12);
  EXPECT_EQ(I(1, 0), 12);
  EXPECT_EQ(I(0, 5), 13);
  EXPECT_EQ(I(1, 1), 22);
  EXPECT_EQ(I(1, 5), 23);
  EXPECT_EQ(I(5, 5), 33);
  EXPECT_EQ(I(2, 2), 0);
  EXPECT_NEAR(Pose2::FromSE3(graph->edges[0].T_from_to).theta_rad, -4 + 2 * M_PI, 1e-12);
}

void ExpectRoundTrip(const PoseGraph& original) {
  const core::Expected<PoseGraph> read = ParseG2o(FormatG2o(original), "round_trip.g2o");
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->dimension, original.dimension);
  ASSERT_EQ(read->vertices.size(), original.vertices.size());
  for (const auto& [id, vertex] : original.vertices) {
    EXPECT_TRUE(PosesNear(read->Pose(id), vertex.T_W_V, 1e-12, 1e-12)) << id;
    EXPECT_EQ(read->vertices.at(id).fixed, vertex.fixed) << id;
  }
  ASSERT_EQ(read->edges.size(), original.edges.size());
  for (size_t k = 0; k < original.edges.size(); ++k) {
    const PoseGraphEdge &a = original.edges[k], &b = read->edges[k];
    EXPECT_EQ(a.from, b.from);
    EXPECT_EQ(a.to, b.to);
    EXPECT_EQ(a.is_loop, b.is_loop);
    EXPECT_TRUE(PosesNear(a.T_from_to, b.T_from_to, 1e-12, 1e-12)) << k;
    EXPECT_EQ(a.information, b.information) << k;  // scaled by powers of two: exact
  }
}

TEST(G2o, RoundTripsSynthetic2dAnd3dGraphs) {
  for (const GraphDimension dimension : {GraphDimension::k2d, GraphDimension::k3d}) {
    synthetic::SyntheticPoseGraphOptions options;
    options.dimension = dimension;
    options.num_vertices = 200;
    options.false_loop_fraction = 0.2;
    synthetic::SyntheticPoseGraph synthetic = synthetic::MakeSyntheticPoseGraph(options).value();
    synthetic.graph.vertices.at(3).fixed = true;
    synthetic.graph.vertices.at(0).fixed = true;
    synthetic.graph.edges[5].information(0, 1) = synthetic.graph.edges[5].information(1, 0) = 7.0;
    ExpectRoundTrip(synthetic.graph);
  }
}

TEST(G2o, WriteAndReadAFile) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "longmap_posegraph_g2o_test.g2o").string();
  synthetic::SyntheticPoseGraphOptions options;
  options.num_vertices = 20;
  const PoseGraph graph = synthetic::MakeSyntheticPoseGraph(options).value().graph;
  ASSERT_TRUE(WriteG2o(graph, path).ok());
  const core::Expected<PoseGraph> read = ReadG2o(path);
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->edges.size(), graph.edges.size());
  std::filesystem::remove(path);
  EXPECT_FALSE(ReadG2o(path).ok());
}

std::string ErrorOf(const std::string& text) {
  const core::Expected<PoseGraph> graph = ParseG2o(text, "bad.g2o");
  EXPECT_FALSE(graph.ok());
  return graph.ok() ? "" : graph.status().message();
}

TEST(G2o, RejectsMalformedLinesWithFileLineAndField) {
  const std::string v0 = "VERTEX_SE2 0 0 0 0\n";
  EXPECT_EQ(ErrorOf(v0 + "VERTEX_SE2 1 0 abc 0\n"),
            "bad.g2o:2: VERTEX_SE2 field 'y': expected a finite number, got 'abc'");
  EXPECT_EQ(ErrorOf(v0 + "VERTEX_SE2 x 0 0 0\n"),
            "bad.g2o:2: VERTEX_SE2 field 'id': expected an integer, got 'x'");
  EXPECT_EQ(ErrorOf(v0 + "EDGE_SE2 0 1 1 0 0 1 0 0 1 0\n"),
            "bad.g2o:2: EDGE_SE2: expected 11 fields after the tag, got 10");
  EXPECT_EQ(ErrorOf(v0 + "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 nan\n"),
            "bad.g2o:2: EDGE_SE2 field 'I33': expected a finite number, got 'nan'");
  EXPECT_EQ(ErrorOf(v0 + "EDGE_SE2 0 0 1 0 0 1 0 0 1 0 1\n"),
            "bad.g2o:2: EDGE_SE2: edge joins vertex 0 to itself");
  EXPECT_EQ(ErrorOf(v0 + "EDGE_SE2 0 1 1 0 0 1 2 0 1 0 1\n"),
            "bad.g2o:2: EDGE_SE2: information matrix is not positive semi-definite (eigenvalue "
            "-1)");
  EXPECT_EQ(ErrorOf(v0 + "\nVERTEX_SE2 0 1 1 1\n"),
            "bad.g2o:3: VERTEX_SE2: vertex 0 defined twice (first on line 1)");
  EXPECT_EQ(ErrorOf(v0 + "VERTEX_SE3:QUAT 1 0 0 0 0 0 0 1\n"),
            "bad.g2o:2: VERTEX_SE3:QUAT: a 3d record in a 2d graph (line 1)");
  EXPECT_EQ(ErrorOf("VERTEX_SE3:QUAT 1 0 0 0 0 0 0 0\n"),
            "bad.g2o:1: VERTEX_SE3:QUAT: quaternion (qx qy qz qw) has zero norm");
  EXPECT_EQ(ErrorOf(v0 + "VERTEX_XY 1 0 0\n"),
            "bad.g2o:2: unsupported tag 'VERTEX_XY' (expected VERTEX_SE2, EDGE_SE2, "
            "VERTEX_SE3:QUAT, EDGE_SE3:QUAT or FIX)");
  EXPECT_EQ(ErrorOf(v0 + "FIX 0 5\n"),
            "bad.g2o:2: FIX: vertex 5 is used by no VERTEX or EDGE line");
  EXPECT_EQ(ErrorOf(v0 + "FIX\n"), "bad.g2o:2: FIX: expected at least one vertex id");
  EXPECT_EQ(ErrorOf("# nothing\n\n"), "bad.g2o: no vertices or edges");
}

TEST(PoseGraph, GaugeFixesOneVertexPerComponentWithoutAFixedOne) {
  const std::string text =
      "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n"
      "EDGE_SE2 1 2 1 0 0 1 0 0 1 0 1\n"
      "EDGE_SE2 5 6 1 0 0 1 0 0 1 0 1\n"
      "EDGE_SE2 8 9 1 0 0 1 0 0 1 0 1\n"
      "FIX 9\n";
  const PoseGraph graph = ParseG2o(text, "g.g2o").value();
  EXPECT_EQ(GaugeVertices(graph), (std::vector<int64_t>{0, 5, 9}));
}

}  // namespace
}  // namespace longmap::posegraph
