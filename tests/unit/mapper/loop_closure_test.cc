#include <cmath>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "mapper/synthetic/synthetic_sessions.h"
#include "mapper/loop_closure/loop_detection.h"
#include "mapper/loop_closure/relaxation.h"
#include "shared/eval/alignment.h"
#include "shared/eval/ate.h"
#include "shared/map/consistency.h"

namespace longmap::loop_closure {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// One mission driving 1.3 turns of the ring: the last 0.3 turn revisits the start after one turn
// (12.6 s > the 10 s separation), with odometry drift so that relaxation has something to fix.
synthetic::SyntheticSessions Revisiting(double length_turns, uint64_t seed) {
  synthetic::SyntheticSessionsOptions options;
  options.sessions = {{0.0, length_turns, 0.0, {0, 0, 0}}};
  options.step_translation_sigma_m = 0.003;
  options.step_rotation_sigma_rad = 0.001;
  options.step_yaw_bias_rad = 0.0005;
  options.seed = seed;
  map::IdGenerator ids(seed);
  auto sessions = synthetic::BuildSyntheticSessions(options, &ids);
  LONGMAP_CHECK(sessions.ok(), sessions.status().ToString());
  return std::move(sessions).value();
}

double VertexAteRmse(const map::Map& map) {
  std::vector<Eigen::Vector3d> estimated, truth;
  for (const map::MissionId& m : map.mission_ids()) {
    for (const map::VertexId& v : map.MissionVertices(m)) {
      estimated.push_back(map.T_G_I(v).t());
      truth.push_back(map.vertex(v).T_W_I_ground_truth->t());
    }
  }
  auto alignment = eval::AlignUmeyama(estimated, truth, /*with_scale=*/false);
  LONGMAP_CHECK(alignment.ok(), alignment.status().ToString());
  for (Eigen::Vector3d& p : estimated) p = *alignment * p;
  return eval::ComputeAte(truth, estimated).stats_m.rmse;
}

TEST(LoopDetectionTest, FindsThePlantedRevisitsAndNothingElse) {
  const synthetic::SyntheticSessions sessions = Revisiting(1.3, 21);
  const map::Map& map = sessions.map;
  auto result = DetectLoopClosures(map, LoopDetectionOptions{});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  // The revisit spans ~0.3 turn = ~38 vertices; most of them close a loop.
  EXPECT_GT(result->loops.size(), 15u);
  for (const LoopCandidate& loop : result->loops) {
    const map::Vertex& a = map.vertex(loop.from);
    const map::Vertex& b = map.vertex(loop.to);
    EXPECT_GE(std::llabs(a.t_ns - b.t_ns), core::SecondsToNs(10.0));
    // A true revisit: the two vertices are at the same place (ground truth), and the measured
    // relative pose is the true one up to the local noise.
    const core::SE3 true_T_A_B = a.T_W_I_ground_truth->Inverse() * *b.T_W_I_ground_truth;
    EXPECT_LT(true_T_A_B.t().norm(), 3.0);
    EXPECT_LT(core::TranslationDistance(loop.T_A_B, true_T_A_B), /*max_error_m=*/0.1);
    EXPECT_LT(core::RotationDistance(loop.T_A_B, true_T_A_B), /*max_error_rad=*/1.0 * kDeg);
    EXPECT_GE(loop.inliers, 20);
  }
  // Every landmark match is the same world point seen twice.
  ASSERT_GT(result->landmark_matches.size(), 100u);
  for (const LandmarkMatch& match : result->landmark_matches) {
    EXPECT_NE(match.query, match.matched);
    EXPECT_EQ(sessions.world_point.at(match.query), sessions.world_point.at(match.matched));
  }
}

TEST(LoopDetectionTest, NoRevisitNoLoop) {
  const synthetic::SyntheticSessions sessions = Revisiting(0.8, 22);
  auto result = DetectLoopClosures(sessions.map, LoopDetectionOptions{});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_GT(result->queried_frames, 100);
  EXPECT_TRUE(result->loops.empty());
  EXPECT_TRUE(result->landmark_matches.empty());
}

TEST(LoopDetectionTest, WithoutAnAnchoredMissionDetectionFails) {
  synthetic::SyntheticSessionsOptions options;  // two missions, neither anchored
  map::IdGenerator ids(5);
  auto sessions = synthetic::BuildSyntheticSessions(options, &ids);
  ASSERT_TRUE(sessions.ok());
  const auto result = DetectLoopClosures(sessions->map, LoopDetectionOptions{});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().message(), "loop detection: no mission has a known base frame (run align first)");
}

TEST(RelaxationTest, LoopsReduceTheDriftAndAPlantedFalseLoopIsSwitchedOff) {
  synthetic::SyntheticSessions sessions = Revisiting(1.3, 23);
  map::Map& map = sessions.map;
  const double ate_before = VertexAteRmse(map);
  // A false loop: the first vertex "seen" again half a turn later, 12 m away, as if at the start.
  const std::vector<map::VertexId>& vertices = map.MissionVertices(sessions.missions[0]);
  map::IdGenerator ids(99);
  map::LoopClosureEdge wrong;
  wrong.T_A_B = core::SE3::Identity();
  wrong.covariance = core::Matrix6d::Identity() * 1e-4;
  wrong.switch_variance = LoopDetectionOptions{}.switch_variance;
  const map::EdgeId wrong_id = ids.Next<map::EdgeId>();
  ASSERT_TRUE(map.AddEdge({wrong_id, vertices[2], vertices[vertices.size() / 2], wrong}).ok());

  auto report = RelaxMap(&map, RelaxationOptions{}, &ids);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_TRUE(report->optimized);
  EXPECT_GT(report->loop_edges_added, 15);
  EXPECT_EQ(report->loop_edges_total, report->loop_edges_added + 1);
  EXPECT_GT(report->landmarks_moved, 0);
  const double ate_after = VertexAteRmse(map);
  std::printf("vertex ATE rmse: %.3f m before relax, %.3f m after\n", ate_before, ate_after);
  EXPECT_LT(ate_after, 0.5 * ate_before);
  EXPECT_LT(std::get<map::LoopClosureEdge>(map.edge(wrong_id).data).switch_variable, 0.1);
  EXPECT_TRUE(map::CheckConsistency(map).ok()) << map::CheckConsistency(map).ToString();
}

TEST(RelaxationTest, LandmarksFollowTheirFirstObserver) {
  synthetic::SyntheticSessions sessions = Revisiting(0.2, 24);
  map::Map& map = sessions.map;
  std::unordered_map<map::VertexId, core::SE3> before;
  for (const auto& [id, v] : map.vertices()) before.emplace(id, v.T_M_I);
  // Move the vertices by a known rigid correction; each landmark must follow its first observer.
  const core::SE3 correction(core::ExpSO3(Eigen::Vector3d(0, 0, 0.1)), Eigen::Vector3d(1, 2, 3));
  std::unordered_map<map::LandmarkId, Eigen::Vector3d> p_before;
  for (const auto& [id, l] : map.landmarks()) p_before.emplace(id, l.p_M);
  for (const map::VertexId& v : map.MissionVertices(sessions.missions[0])) {
    map.MutableVertex(v).T_M_I = correction * map.vertex(v).T_M_I;
  }
  EXPECT_EQ(MoveLandmarksWithVertices(before, &map), static_cast<int64_t>(map.num_landmarks()));
  for (const auto& [id, l] : map.landmarks()) {
    EXPECT_LT((l.p_M - correction * p_before.at(id)).norm(), 1e-9);
  }
}

}  // namespace
}  // namespace longmap::loop_closure
