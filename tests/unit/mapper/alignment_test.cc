#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "mapper/alignment/mission_alignment.h"
#include "mapper/alignment/transform_ransac.h"
#include "mapper/synthetic/synthetic_sessions.h"
#include "shared/core/so3.h"
#include "shared/map/consistency.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::alignment {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

core::SE3 Perturbed(const core::SE3& T, double sigma_m, double sigma_rad, std::mt19937_64* rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  core::Vector6d xi;
  for (int i = 0; i < 3; ++i) xi[i] = sigma_m * gauss(*rng);
  for (int i = 3; i < 6; ++i) xi[i] = sigma_rad * gauss(*rng);
  return T * core::SE3::Exp(xi);
}

// 30 estimates around the truth (5 cm, 0.5 deg) and 20 planted wrong ones, shuffled in.
std::vector<TransformEstimate> PlantedEstimates(const core::SE3& truth, std::vector<uint32_t>* true_inliers) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<TransformEstimate> estimates;
  for (int i = 0; i < 50; ++i) {
    TransformEstimate e;
    e.covariance = core::Matrix6d::Identity() * 1e-4;
    if (i % 5 == 1 || i % 5 == 3) {
      // Wrong: a look-alike place 5-20 m away, any heading.
      const Eigen::Vector3d offset(uniform(rng), uniform(rng), 0.1 * uniform(rng));
      e.T = core::SE3(core::RotationZ(3.0 * uniform(rng)), truth.t() + (5.0 + 15.0 * std::abs(uniform(rng))) *
                                                                             offset.normalized());
    } else {
      e.T = Perturbed(truth, 0.05, 0.5 * kDeg, &rng);
      true_inliers->push_back(static_cast<uint32_t>(i));
    }
    estimates.push_back(e);
  }
  return estimates;
}

TEST(TransformRansacTest, RejectsPlantedWrongEstimatesAndRecoversTheTransform) {
  const core::SE3 truth(core::RotationZ(0.7), Eigen::Vector3d(3.0, -2.0, 0.5));
  std::vector<uint32_t> true_inliers;
  const std::vector<TransformEstimate> estimates = PlantedEstimates(truth, &true_inliers);
  const core::Expected<TransformRansacResult> result_or = EstimateTransformRansac(estimates, TransformRansacOptions{});
  ASSERT_TRUE(result_or.ok()) << result_or.status().ToString();
  const TransformRansacResult& result = *result_or;
  ASSERT_TRUE(result.accepted);
  EXPECT_EQ(result.inliers, true_inliers);
  EXPECT_DOUBLE_EQ(result.inlier_ratio, 30.0 / 50.0);
  // 30 estimates of 5 cm / 0.5 deg noise: the mean is ~1 cm / 0.1 deg off.
  EXPECT_TRUE(testing::PosesNear(result.T, truth, /*max_translation_m=*/0.03, /*max_rotation_rad=*/0.3 * kDeg));
  // Yaw only: no roll or pitch in the result.
  EXPECT_NEAR(result.T.R()(2, 2), 1.0, 1e-12);
  // The covariance is positive in the free directions and zero in roll and pitch.
  EXPECT_GT(result.covariance(0, 0), 0.0);
  EXPECT_GT(result.covariance(5, 5), 0.0);
  EXPECT_EQ(result.covariance(3, 3), 0.0);
  EXPECT_EQ(result.covariance(4, 4), 0.0);
}

TEST(TransformRansacTest, SixDofRecoversATiltThatYawOnlyCannot) {
  const core::SE3 truth(core::ExpSO3(Eigen::Vector3d(0.08, -0.05, 0.7)), Eigen::Vector3d(1.0, 2.0, 0.0));
  std::vector<uint32_t> true_inliers;
  const std::vector<TransformEstimate> estimates = PlantedEstimates(truth, &true_inliers);
  TransformRansacOptions six_dof;
  six_dof.yaw_only = false;
  const core::Expected<TransformRansacResult> full_or = EstimateTransformRansac(estimates, six_dof);
  ASSERT_TRUE(full_or.ok()) << full_or.status().ToString();
  const TransformRansacResult& full = *full_or;
  ASSERT_TRUE(full.accepted);
  EXPECT_TRUE(testing::PosesNear(full.T, truth, 0.03, 0.3 * kDeg));
  const core::Expected<TransformRansacResult> yaw_or = EstimateTransformRansac(estimates, TransformRansacOptions{});
  ASSERT_TRUE(yaw_or.ok()) << yaw_or.status().ToString();
  const TransformRansacResult& yaw = *yaw_or;
  ASSERT_TRUE(yaw.accepted);
  // The tilt of ~5.4 deg stays as rotation error of the yaw-only estimate.
  EXPECT_GT(core::RotationDistance(yaw.T, truth), 4.0 * kDeg);
}

TEST(TransformRansacTest, TooFewConsistentEstimatesAreRejected) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uniform(-50.0, 50.0);
  std::vector<TransformEstimate> estimates;
  const core::SE3 truth(core::RotationZ(0.2), Eigen::Vector3d(1, 1, 0));
  for (int i = 0; i < 3; ++i) estimates.push_back({Perturbed(truth, 0.05, 0.005, &rng)});
  for (int i = 0; i < 27; ++i) {
    estimates.push_back({core::SE3(core::RotationZ(uniform(rng)), Eigen::Vector3d(uniform(rng), uniform(rng), 0))});
  }
  const core::Expected<TransformRansacResult> result_or = EstimateTransformRansac(estimates, TransformRansacOptions{});
  ASSERT_TRUE(result_or.ok()) << result_or.status().ToString();
  const TransformRansacResult& result = *result_or;
  EXPECT_FALSE(result.accepted);
  EXPECT_EQ(result.inliers.size(), 3u);  // 3 / 30 = 0.1 < 0.2
}

TEST(TransformRansacTest, InvalidOptionsNameTheField) {
  TransformRansacOptions options;
  options.max_rotation_deg = 200.0;
  EXPECT_EQ(options.Validate().message(), "transform RANSAC: max_rotation_deg 200: expected in (0, 180]");
  options = {};
  options.min_inliers = 0;
  EXPECT_EQ(options.Validate().message(), "transform RANSAC: min_inliers 0: expected >= 1");
  EXPECT_EQ(EstimateTransformRansac({}, options).status().message(),
            "transform RANSAC: min_inliers 0: expected >= 1");
}

// The true T_G_M of mission k when mission 0 (drift-free at its start) defines G.
core::SE3 TrueTGM(const synthetic::SyntheticSessions& s, size_t k) {
  return s.true_T_W_M.at(s.missions[0]).Inverse() * s.true_T_W_M.at(s.missions[k]);
}

TEST(MissionAlignmentTest, RecoversTheKnownTransformBetweenTwoMissions) {
  synthetic::SyntheticSessionsOptions options;
  options.sessions = {{0.0, 0.4, 0.0, {0, 0, 0}}, {0.15, 0.4, 1.1, {4.0, -3.0, 0.0}}};
  map::IdGenerator ids(11);
  auto sessions = synthetic::BuildSyntheticSessions(options, &ids);
  ASSERT_TRUE(sessions.ok()) << sessions.status().ToString();
  map::Map& map = sessions->map;
  map.MutableMission(sessions->missions[0]).base_frame_known = true;

  auto report = AlignMissions(&map, MissionAlignmentOptions{});
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  ASSERT_EQ(report->aligned.size(), 1u);
  EXPECT_TRUE(report->unaligned.empty());
  const map::Mission& aligned = map.mission(sessions->missions[1]);
  EXPECT_TRUE(aligned.base_frame_known);
  // No drift, 0.5 px keypoint noise: the transform is recovered to a few cm and a tenth of a degree.
  EXPECT_TRUE(testing::PosesNear(aligned.T_G_M, TrueTGM(*sessions, 1), /*max_translation_m=*/0.05,
                                 /*max_rotation_rad=*/0.2 * kDeg));
  EXPECT_GT(aligned.T_G_M_covariance(0, 0), 0.0);
  ASSERT_EQ(report->pairs.size(), 1u);
  EXPECT_GT(report->pairs[0].localized_frames, 10);
  EXPECT_TRUE(map::CheckConsistency(map).ok());
}

TEST(MissionAlignmentTest, AnchorsThroughASingleOverlapAndReportsTheIsolatedMission) {
  // Wall arcs seen (turns): s0 -0.06..0.26, s1 0.06..0.44, s2 0.27..0.64 (only s1), s3 0.69..0.91.
  synthetic::SyntheticSessionsOptions options;
  options.sessions = {{0.0, 0.2, 0.0, {0, 0, 0}},
                      {0.12, 0.26, -0.6, {2.0, 1.0, 0.0}},
                      {0.33, 0.25, 2.0, {-5.0, 3.0, 0.2}},
                      {0.75, 0.1, 0.3, {1.0, 1.0, 0.0}}};
  map::IdGenerator ids(12);
  auto sessions = synthetic::BuildSyntheticSessions(options, &ids);
  ASSERT_TRUE(sessions.ok()) << sessions.status().ToString();
  map::Map& map = sessions->map;
  // No mission known: the first becomes the reference.
  auto report = AlignMissions(&map, MissionAlignmentOptions{});
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  ASSERT_EQ(report->known_before, std::vector<map::MissionId>{sessions->missions[0]});
  EXPECT_EQ(report->aligned, (std::vector<map::MissionId>{sessions->missions[1], sessions->missions[2]}));
  EXPECT_EQ(report->unaligned, std::vector<map::MissionId>{sessions->missions[3]});
  for (size_t k = 1; k <= 2; ++k) {
    EXPECT_TRUE(testing::PosesNear(map.mission(sessions->missions[k]).T_G_M, TrueTGM(*sessions, k), 0.05,
                                   0.2 * kDeg))
        << "mission " << k;
  }
  EXPECT_TRUE(map.mission(sessions->missions[0]).base_frame_known);
  EXPECT_FALSE(map.mission(sessions->missions[3]).base_frame_known);
  // s2 was tried against s0 (no overlap: rejected) before s1 anchored it.
  int s2_rejected_against_s0 = 0;
  for (const PairAlignment& pair : report->pairs) {
    if (pair.query_mission == sessions->missions[2] && pair.database_mission == sessions->missions[0]) {
      EXPECT_FALSE(pair.accepted);
      ++s2_rejected_against_s0;
    }
  }
  EXPECT_EQ(s2_rejected_against_s0, 1);
}

TEST(MissionAlignmentTest, AnIsolatedFirstMissionDoesNotLeaveTheOthersUnanchored) {
  // s0 sees the wall arc 0.44..0.66 turns alone; s1 and s2 overlap each other on 0.84..0.96.
  synthetic::SyntheticSessionsOptions options;
  options.sessions = {{0.5, 0.1, 0.0, {0, 0, 0}}, {0.75, 0.15, 0.4, {1.0, 0.0, 0.0}}, {0.85, 0.2, -1.0, {0.0, 2.0, 0.0}}};
  map::IdGenerator ids(14);
  auto sessions = synthetic::BuildSyntheticSessions(options, &ids);
  ASSERT_TRUE(sessions.ok());
  map::Map& map = sessions->map;
  const core::SE3 T_G_M1_before = map.mission(sessions->missions[1]).T_G_M;
  auto report = AlignMissions(&map, MissionAlignmentOptions{});
  ASSERT_TRUE(report.ok());
  // The largest group {s1, s2} defines G through its root s1, which keeps its T_G_M.
  EXPECT_EQ(report->known_before, std::vector<map::MissionId>{sessions->missions[1]});
  EXPECT_EQ(report->aligned, std::vector<map::MissionId>{sessions->missions[2]});
  EXPECT_EQ(report->unaligned, std::vector<map::MissionId>{sessions->missions[0]});
  EXPECT_FALSE(map.mission(sessions->missions[0]).base_frame_known);
  EXPECT_TRUE(map.mission(sessions->missions[1]).base_frame_known);
  EXPECT_TRUE(testing::PosesNear(map.mission(sessions->missions[1]).T_G_M, T_G_M1_before, 0.0, 0.0));
  const core::SE3 true_T_M1_M2 =
      sessions->true_T_W_M.at(sessions->missions[1]).Inverse() * sessions->true_T_W_M.at(sessions->missions[2]);
  EXPECT_TRUE(testing::PosesNear(map.mission(sessions->missions[2]).T_G_M, T_G_M1_before * true_T_M1_M2, 0.05,
                                 0.2 * kDeg));
}

TEST(MissionAlignmentTest, DriftingMissionIsAlignedWithinItsDrift) {
  synthetic::SyntheticSessionsOptions options;
  options.sessions = {{0.0, 0.5, 0.0, {0, 0, 0}}, {0.2, 0.5, 0.4, {1.0, 2.0, 0.0}}};
  options.step_translation_sigma_m = 0.003;
  options.step_rotation_sigma_rad = 0.001;
  options.step_yaw_bias_rad = 0.0003;
  map::IdGenerator ids(13);
  auto sessions = synthetic::BuildSyntheticSessions(options, &ids);
  ASSERT_TRUE(sessions.ok());
  auto report = AlignMissions(&sessions->map, MissionAlignmentOptions{});
  ASSERT_TRUE(report.ok());
  ASSERT_EQ(report->aligned.size(), 1u);
  // Both missions drift (~0.5 deg yaw over the half turn); the estimate is within that.
  EXPECT_TRUE(testing::PosesNear(sessions->map.mission(sessions->missions[1]).T_G_M, TrueTGM(*sessions, 1),
                                 /*max_translation_m=*/0.3, /*max_rotation_rad=*/1.5 * kDeg));
}

TEST(MissionAlignmentTest, InvalidOptionsAreRejectedBeforeTheMapChanges) {
  map::Map map;
  MissionAlignmentOptions options;
  options.vertex_stride = 0;
  const auto report = AlignMissions(&map, options);
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.status().message(), "alignment: vertex_stride must be >= 1, got 0");
}

}  // namespace
}  // namespace longmap::alignment
