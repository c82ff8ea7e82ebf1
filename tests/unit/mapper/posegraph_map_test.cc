// The map::Map <-> pose-graph conversion (mapper/posegraph/map_pose_graph.h): a drifted mission
// with exact odometry, one true and one false loop closure, relaxed with switchable constraints
// and written back, must come out at the truth with the false loop switched off.

#include <cmath>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "mapper/posegraph/map_pose_graph.h"
#include "mapper/posegraph/optimizer.h"
#include "shared/core/so3.h"
#include "tests/testing/pose_matchers.h"
#include "tests/unit/mapper/hand_built_map.h"

namespace longmap::posegraph {
namespace {

using testing::PosesNear;

// A circle of n poses in the mission frame, heading along the tangent.
std::vector<core::SE3> Circle(int n) {
  std::vector<core::SE3> poses;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    poses.emplace_back(
        core::RotationZ(a + M_PI / 2),
        Eigen::Vector3d(5.0 * std::cos(a), 5.0 * std::sin(a), 0.1 * std::sin(3 * a)));
  }
  return poses;
}

struct DriftedMap {
  testing::HandBuiltMap h;
  std::vector<core::SE3> truth;  // T_M_I
  map::EdgeId true_loop, false_loop;
};

DriftedMap MakeDriftedMap(map::IdGenerator* ids) {
  DriftedMap d;
  constexpr int kVertices = 40;
  d.truth = Circle(kVertices);
  d.h = testing::BuildHandMap(d.truth, std::vector<std::vector<int>>(kVertices), {}, ids);
  map::Map& map = d.h.map;
  map.MutableMission(d.h.mission).T_G_M =
      core::SE3(core::ExpSO3(Eigen::Vector3d(0.1, -0.2, 0.7)), Eigen::Vector3d(10, -4, 2));
  // The stored poses drift in yaw (0.01 rad per vertex), as VIO would; the odometry edges are
  // exact (BuildHandMap makes them from the truth).
  for (int i = 1; i < kVertices; ++i) {
    const core::SE3 drifted_step =
        d.truth[i - 1].Inverse() * d.truth[i] *
        core::SE3(core::RotationZ(0.01), Eigen::Vector3d(0.01, 0.0, 0.0));
    map.MutableVertex(d.h.vertices[i]).T_M_I = map.vertex(d.h.vertices[i - 1]).T_M_I * drifted_step;
  }
  map::LoopClosureEdge loop;
  loop.T_A_B = d.truth[0].Inverse() * d.truth[kVertices - 1];
  loop.covariance = core::Matrix6d::Identity() * 1e-4;
  loop.switch_variance = 0.01;
  d.true_loop = ids->Next<map::EdgeId>();
  EXPECT_TRUE(map.AddEdge({d.true_loop, d.h.vertices[0], d.h.vertices[kVertices - 1], loop}).ok());
  map::LoopClosureEdge wrong = loop;
  wrong.T_A_B = core::SE3(core::RotationZ(2.0), Eigen::Vector3d(3, 1, 0));  // 10 vs 20 apart
  d.false_loop = ids->Next<map::EdgeId>();
  EXPECT_TRUE(map.AddEdge({d.false_loop, d.h.vertices[10], d.h.vertices[20], wrong}).ok());
  return d;
}

TEST(MapPoseGraph, RelaxingADriftedMissionRecoversTheTruthAndSwitchesOffTheFalseLoop) {
  map::IdGenerator ids(5);
  DriftedMap d = MakeDriftedMap(&ids);
  MapPoseGraphOptions options;
  options.odometry_from_imu_edges = false;
  core::Expected<MapPoseGraph> built = BuildMapPoseGraph(d.h.map, options);
  ASSERT_TRUE(built.ok()) << built.status().ToString();
  ASSERT_EQ(built->graph.vertices.size(), 40u);
  ASSERT_EQ(built->graph.edges.size(), 39u + 2u);
  EXPECT_EQ(built->graph.NumLoopEdges(), 2u);
  // Vertices are in T_G_I: the mission's base frame is applied.
  const map::Mission& mission = d.h.map.mission(d.h.mission);
  EXPECT_TRUE(PosesNear(built->graph.Pose(0), mission.T_G_M * d.truth[0], 1e-12, 1e-12));
  // Covariance 1e-4 I is information 1e4 I.
  EXPECT_NEAR(built->graph.edges[0].information(3, 3), 1e4, 1e-6);

  PoseGraphOptimizerOptions optimizer;
  optimizer.robust = RobustKernel::kSwitchable;
  const core::Expected<PoseGraphSolveSummary> summary = OptimizePoseGraph(optimizer, &built->graph);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->loops_switched_off, 1u);
  ASSERT_TRUE(ApplyPoseGraphToMap(*built, &d.h.map).ok());

  // Exact odometry and an exact loop: the optimum is the truth (vertex 0 is the gauge, at truth)
  // but for the pull of the switched-off loop, whose s is small, not zero (measured 1.2e-6 rad).
  // The drift removed was 0.39 rad and 0.4 m.
  for (size_t i = 0; i < d.truth.size(); ++i) {
    EXPECT_TRUE(PosesNear(d.h.map.vertex(d.h.vertices[i]).T_M_I, d.truth[i],
                          /*max_translation_m=*/1e-4, /*max_rotation_rad=*/1e-5))
        << i;
  }
  const auto switch_of = [&](const map::EdgeId& id) {
    return std::get<map::LoopClosureEdge>(d.h.map.edge(id).data).switch_variable;
  };
  EXPECT_GT(switch_of(d.true_loop), 0.99);
  EXPECT_LT(switch_of(d.false_loop), 0.5);
}

TEST(MapPoseGraph, ImuOnlyStretchesGetOdometryFromTheCurrentPoses) {
  map::IdGenerator ids(6);
  DriftedMap d = MakeDriftedMap(&ids);
  // Remove the relative-pose edges of the first 10 steps: only IMU edges join those vertices.
  for (int i = 1; i <= 10; ++i) {
    const map::EdgeId rel =
        d.h.map.FindEdge(d.h.vertices[i - 1], d.h.vertices[i], map::EdgeType::kRelativePose);
    ASSERT_TRUE(d.h.map.RemoveEdge(rel).ok());
  }
  MapPoseGraphOptions options;
  options.imu_odometry_translation_sigma_m = 0.1;
  const MapPoseGraph built = BuildMapPoseGraph(d.h.map, options).value();
  ASSERT_EQ(built.graph.edges.size(), 41u);
  size_t from_imu = 0;
  for (size_t k = 0; k < built.graph.edges.size(); ++k) {
    if (built.edge_ids[k].valid()) continue;
    ++from_imu;
    const PoseGraphEdge& e = built.graph.edges[k];
    const core::SE3 current = d.h.map.vertex(built.vertex_ids[e.from]).T_M_I.Inverse() *
                              d.h.map.vertex(built.vertex_ids[e.to]).T_M_I;
    EXPECT_TRUE(PosesNear(e.T_from_to, current, 1e-12, 1e-12));
    EXPECT_NEAR(e.information(0, 0), 100.0, 1e-9);  // 1 / 0.1^2
  }
  EXPECT_EQ(from_imu, 10u);
  options.odometry_from_imu_edges = false;
  EXPECT_EQ(BuildMapPoseGraph(d.h.map, options).value().graph.edges.size(), 31u);
}

TEST(MapPoseGraph, RejectsASingularCovarianceAndAStaleGraph) {
  map::IdGenerator ids(7);
  DriftedMap d = MakeDriftedMap(&ids);
  std::get<map::LoopClosureEdge>(d.h.map.MutableEdge(d.true_loop).data).covariance.setZero();
  EXPECT_EQ(BuildMapPoseGraph(d.h.map, {}).status().message(),
            "edge " + d.true_loop.Hex() + ": covariance is not symmetric positive definite");
  std::get<map::LoopClosureEdge>(d.h.map.MutableEdge(d.true_loop).data).covariance =
      core::Matrix6d::Identity();
  const MapPoseGraph built = BuildMapPoseGraph(d.h.map, {}).value();
  ASSERT_TRUE(d.h.map.RemoveEdge(d.false_loop).ok());
  const core::SE3 before = d.h.map.vertex(d.h.vertices[5]).T_M_I;
  EXPECT_EQ(ApplyPoseGraphToMap(built, &d.h.map).message(),
            "edge " + d.false_loop.Hex() + " is not in the map");
  EXPECT_TRUE(PosesNear(d.h.map.vertex(d.h.vertices[5]).T_M_I, before, 0.0, 0.0));
}

}  // namespace
}  // namespace longmap::posegraph
