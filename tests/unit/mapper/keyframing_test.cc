// Keyframing keeps exactly the vertices maplab's rules say, in maplab's test order, plus exactly the
// vertices the landmark-support rule needs; kept vertices keep every observation, and the rest are
// merged without losing IMU samples, relative-pose information or supported landmarks.

#include "mapper/keyframing/keyframing.h"

#include <cmath>
#include <random>

#include <Eigen/Cholesky>

#include <gtest/gtest.h>

#include "shared/core/so3.h"
#include "shared/map/consistency.h"
#include "tests/testing/pose_matchers.h"
#include "tests/unit/mapper/hand_built_map.h"

namespace longmap::keyframing {
namespace {

using testing::BuildHandMap;

std::vector<Eigen::Vector3d> Wall(int n) {
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) points.emplace_back(-2.0 + 0.05 * i, 4.0, 0.3 * std::sin(i));
  return points;
}

std::vector<int> Range(int begin, int end) {
  std::vector<int> r;
  for (int i = begin; i < end; ++i) r.push_back(i);
  return r;
}

// The indices (into h.vertices) and reasons of the keyframes maplab's rules select.
std::vector<std::pair<int, KeyframeReason>> Selected(const testing::HandBuiltMap& h,
                                                     const KeyframingOptions& options = {}) {
  std::vector<std::pair<int, KeyframeReason>> out;
  for (const Keyframe& k : SelectKeyframesByRules(h.map, h.mission, options)) {
    const int index = static_cast<int>(std::find(h.vertices.begin(), h.vertices.end(), k.id) - h.vertices.begin());
    out.emplace_back(index, k.reason);
  }
  return out;
}

using R = KeyframeReason;

TEST(KeyframingTest, EveryNthAfterTenDroppedVertices) {
  map::IdGenerator ids(1);
  const int n = 25;  // standing still, always seeing the same 30 landmarks
  const auto h = BuildHandMap(std::vector<core::SE3>(n), std::vector<std::vector<int>>(n, Range(0, 30)), Wall(30), &ids);
  EXPECT_EQ(Selected(h), (std::vector<std::pair<int, R>>{
                             {0, R::kFirst}, {11, R::kEveryNth}, {22, R::kEveryNth}, {24, R::kLast}}));
}

TEST(KeyframingTest, FewerThanTwentySharedLandmarks) {
  map::IdGenerator ids(2);
  const int n = 12;  // vertex i sees landmarks [3i, 3i + 30): 30 - 3 (i - k) shared with keyframe k
  std::vector<std::vector<int>> observed;
  for (int i = 0; i < n; ++i) observed.push_back(Range(3 * i, 3 * i + 30));
  const auto h = BuildHandMap(std::vector<core::SE3>(n), observed, Wall(3 * n + 30), &ids);
  // 21 shared at i - k = 3 keeps the vertex dropped, 18 at i - k = 4 makes it a keyframe.
  EXPECT_EQ(Selected(h), (std::vector<std::pair<int, R>>{{0, R::kFirst},
                                                         {4, R::kFewSharedLandmarks},
                                                         {8, R::kFewSharedLandmarks},
                                                         {11, R::kLast}}));
}

TEST(KeyframingTest, DistanceOfThreeQuartersOfAMetre) {
  map::IdGenerator ids(3);
  std::vector<core::SE3> poses;
  for (int i = 0; i < 11; ++i) poses.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.3 * i, 0, 0));
  const auto h = BuildHandMap(poses, std::vector<std::vector<int>>(11, Range(0, 30)), Wall(30), &ids);
  // 0.6 m < 0.75 m <= 0.9 m.
  EXPECT_EQ(Selected(h), (std::vector<std::pair<int, R>>{
                             {0, R::kFirst}, {3, R::kDistance}, {6, R::kDistance}, {9, R::kDistance}, {10, R::kLast}}));
}

TEST(KeyframingTest, RotationOfTwentyDegrees) {
  map::IdGenerator ids(4);
  std::vector<core::SE3> poses;
  for (int i = 0; i < 11; ++i) {
    poses.emplace_back(core::ExpSO3(Eigen::Vector3d(0, 0, 7.0 * i * M_PI / 180.0)), Eigen::Vector3d::Zero());
  }
  const auto h = BuildHandMap(poses, std::vector<std::vector<int>>(11, Range(0, 30)), Wall(30), &ids);
  // 14 deg < 20 deg <= 21 deg.
  EXPECT_EQ(Selected(h), (std::vector<std::pair<int, R>>{
                             {0, R::kFirst}, {3, R::kRotation}, {6, R::kRotation}, {9, R::kRotation}, {10, R::kLast}}));
}

TEST(KeyframingTest, RulesAreTestedInMaplabsOrder) {
  map::IdGenerator ids(5);
  // 0.07 m a step: at vertex 11, ten were dropped AND the distance is 0.77 m: every-nth wins.
  std::vector<core::SE3> poses;
  for (int i = 0; i < 13; ++i) poses.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.07 * i, 0, 0));
  const auto h = BuildHandMap(poses, std::vector<std::vector<int>>(13, Range(0, 30)), Wall(30), &ids);
  EXPECT_EQ(Selected(h)[1], (std::pair<int, R>{11, R::kEveryNth}));

  // Few shared landmarks and a large rotation at once: the shared-landmark rule wins.
  std::vector<core::SE3> turn = {core::SE3(), core::SE3(core::ExpSO3(Eigen::Vector3d(0, 0, 0.5)), Eigen::Vector3d::Zero()), core::SE3()};
  const auto h2 = BuildHandMap(turn, {Range(0, 30), Range(20, 50), Range(0, 30)}, Wall(50), &ids);
  EXPECT_EQ(Selected(h2)[1], (std::pair<int, R>{1, R::kFewSharedLandmarks}));

  // Thresholds are options.
  KeyframingOptions every_third;
  every_third.kf_every_nth = 2;
  EXPECT_EQ(Selected(h, every_third)[1], (std::pair<int, R>{3, R::kEveryNth}));
}

TEST(KeyframingTest, LoopClosureVerticesAreKept) {
  map::IdGenerator ids(6);
  auto h = BuildHandMap(std::vector<core::SE3>(6), std::vector<std::vector<int>>(6, Range(0, 30)), Wall(30), &ids);
  ASSERT_TRUE(h.map.AddEdge({ids.Next<map::EdgeId>(), h.vertices[2], h.vertices[0], map::LoopClosureEdge{}}).ok());
  EXPECT_EQ(Selected(h), (std::vector<std::pair<int, R>>{{0, R::kFirst}, {2, R::kLoopClosure}, {5, R::kLast}}));
}

// The indices and reasons of the full selection (rules, then landmark support).
std::vector<std::pair<int, KeyframeReason>> SelectedWithSupport(const testing::HandBuiltMap& h,
                                                                const KeyframingOptions& options = {}) {
  std::vector<std::pair<int, KeyframeReason>> out;
  for (const Keyframe& k : SelectKeyframes(h.map, h.mission, options)) {
    const int index = static_cast<int>(std::find(h.vertices.begin(), h.vertices.end(), k.id) - h.vertices.begin());
    out.emplace_back(index, k.reason);
  }
  return out;
}

// Five vertices 0.1 m apart along x, all seeing landmarks 0..29: the rules keep only the first and
// the last, which leaves those landmarks 2 of their 5 observations. Vertex 3 also sees landmark 30
// (its only observation) and 31, which vertex 1 sees too.
testing::HandBuiltMap SupportMap(map::IdGenerator* ids) {
  std::vector<core::SE3> poses;
  for (int i = 0; i < 5; ++i) poses.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1 * i, 0, 0));
  std::vector<std::vector<int>> observed(5, Range(0, 30));
  observed[1].push_back(31);
  observed[3].push_back(30);
  observed[3].push_back(31);
  return BuildHandMap(poses, observed, Wall(32), ids);
}

TEST(KeyframingTest, LandmarkSupportKeepsTheWidestBaselineObserversWhenGainsTie) {
  map::IdGenerator ids(9);
  const auto h = SupportMap(&ids);
  EXPECT_EQ(Selected(h), (std::vector<std::pair<int, R>>{{0, R::kFirst}, {4, R::kLast}}));
  // Landmarks 0..29 have kept observers at x = 0 and 0.4 m; vertices 1, 2 and 3 each make up 30
  // missing observations, and x = 0.2 m is farthest from the kept ones (0.2 m), then x = 0.1 and
  // 0.3 m tie at 0.1 m and the earlier wins. Four observations then satisfy every landmark of
  // 0..29; 30 and 31 have fewer than four and are not protected.
  EXPECT_EQ(SelectedWithSupport(h), (std::vector<std::pair<int, R>>{
                                        {0, R::kFirst}, {1, R::kLandmarkSupport}, {2, R::kLandmarkSupport}, {4, R::kLast}}));
  KeyframingOptions three;
  three.kf_min_landmark_observations = 3;
  EXPECT_EQ(SelectedWithSupport(h, three),
            (std::vector<std::pair<int, R>>{{0, R::kFirst}, {2, R::kLandmarkSupport}, {4, R::kLast}}));
  KeyframingOptions maplab_only;
  maplab_only.kf_min_landmark_observations = 0;
  EXPECT_EQ(SelectedWithSupport(h, maplab_only), Selected(h));
}

TEST(KeyframingTest, LandmarkSupportKeepsOneVertexWhereOneCoversEveryShortfall) {
  // Five vertices 0.1 m apart; 0, 2 and 4 see landmarks 0..59, 1 sees 0..29 and 3 sees 30..59, so
  // the rules keep 0 and 4. With a minimum of three each landmark is one short, and vertex 2
  // alone makes up all 60 shortfalls.
  map::IdGenerator ids(13);
  std::vector<core::SE3> poses;
  for (int i = 0; i < 5; ++i) poses.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1 * i, 0, 0));
  std::vector<std::vector<int>> observed(5, Range(0, 60));
  observed[1] = Range(0, 30);
  observed[3] = Range(30, 60);
  const auto h = BuildHandMap(poses, observed, Wall(60), &ids);
  ASSERT_EQ(Selected(h), (std::vector<std::pair<int, R>>{{0, R::kFirst}, {4, R::kLast}}));
  KeyframingOptions three;
  three.kf_min_landmark_observations = 3;
  EXPECT_EQ(SelectedWithSupport(h, three),
            (std::vector<std::pair<int, R>>{{0, R::kFirst}, {2, R::kLandmarkSupport}, {4, R::kLast}}));
  // With four, every landmark needs both of its dropped observers: 1, 2 and 3.
  EXPECT_EQ(SelectedWithSupport(h), (std::vector<std::pair<int, R>>{{0, R::kFirst},
                                                                    {1, R::kLandmarkSupport},
                                                                    {2, R::kLandmarkSupport},
                                                                    {3, R::kLandmarkSupport},
                                                                    {4, R::kLast}}));
}

TEST(KeyframingTest, BadLandmarksAreNotSupported) {
  map::IdGenerator ids(14);
  auto h = SupportMap(&ids);
  for (int l = 0; l < 30; ++l) h.map.MutableLandmark(h.landmarks[l]).quality = map::LandmarkQuality::kBad;
  EXPECT_EQ(SelectedWithSupport(h), Selected(h));
  // Unknown and good ones are.
  h.map.MutableLandmark(h.landmarks[7]).quality = map::LandmarkQuality::kGood;
  EXPECT_EQ(SelectedWithSupport(h), (std::vector<std::pair<int, R>>{
                                        {0, R::kFirst}, {1, R::kLandmarkSupport}, {2, R::kLandmarkSupport}, {4, R::kLast}}));
}

TEST(KeyframingTest, KeptVerticesKeepEveryObservationAndOrphanedLandmarksAreRemovedAndCounted) {
  map::IdGenerator ids(10);
  auto h = SupportMap(&ids);
  std::vector<std::vector<map::LandmarkId>> links_before;
  for (const map::VertexId& v : h.vertices) links_before.push_back(h.map.vertex(v).frames[0].landmark_ids);
  ASSERT_EQ(h.map.num_observations(), 153u);  // 5 * 30 + 1 + 2

  const auto result = KeyframeMap(&h.map, {});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_TRUE(map::CheckConsistency(h.map).ok()) << map::CheckConsistency(h.map).ToString();
  EXPECT_EQ(h.map.MissionVertices(h.mission),
            (std::vector<map::VertexId>{h.vertices[0], h.vertices[1], h.vertices[2], h.vertices[4]}));
  EXPECT_EQ(result->support_keyframes, 2);
  // Kept vertices: every keypoint still observes what it observed.
  for (const int i : {0, 1, 2, 4}) EXPECT_EQ(h.map.vertex(h.vertices[i]).frames[0].landmark_ids, links_before[i]) << i;
  // Vertex 3's 32 observations left with it; everything else stayed.
  EXPECT_EQ(result->observations_before, 153);
  EXPECT_EQ(result->observations_removed, 32);
  EXPECT_EQ(result->observations_after, 121);
  EXPECT_EQ(h.map.num_observations(), 121u);
  // Landmarks 0..29 keep four observations each; 31 keeps vertex 1's; 30 lost its only one.
  for (int l = 0; l < 30; ++l) EXPECT_EQ(h.map.landmark(h.landmarks[l]).observations.size(), 4u) << l;
  EXPECT_EQ(h.map.landmark(h.landmarks[31]).observations,
            (std::vector<map::Observation>{{h.vertices[1], 0, 30}}));
  EXPECT_FALSE(h.map.HasLandmark(h.landmarks[30]));
  EXPECT_EQ(result->landmarks_removed, 1);
  EXPECT_EQ(h.map.num_landmarks(), 31u);
}

TEST(KeyframingTest, SupportedLandmarksKeepTheMinimumOnASyntheticMap) {
  map::IdGenerator ids(12);
  testing::SyntheticMapOptions synthetic_options;
  synthetic_options.vertices_per_mission = 120;
  synthetic_options.vertex_spacing_m = 0.1;
  map::Map map = testing::BuildSyntheticMap(synthetic_options, &ids).map;
  std::unordered_map<map::LandmarkId, size_t> observations_before;
  for (const auto& [id, l] : map.landmarks()) observations_before[id] = l.observations.size();
  const size_t landmarks_before = map.num_landmarks();
  const auto result = KeyframeMap(&map, {});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_TRUE(map::CheckConsistency(map).ok());
  EXPECT_LT(result->vertices_after, result->vertices_before);
  int64_t removed = 0;
  for (const auto& [id, before] : observations_before) {
    if (!map.HasLandmark(id)) {
      EXPECT_LT(before, 4u);  // only unprotected landmarks can disappear
      ++removed;
      continue;
    }
    const size_t after = map.landmark(id).observations.size();
    EXPECT_GE(after, std::min<size_t>(before, 4)) << id.Hex();
    if (before > 0) {
      EXPECT_GE(after, 1u) << id.Hex();  // a landmark that stays is still observed
    }
  }
  EXPECT_EQ(result->landmarks_removed, removed);
  EXPECT_EQ(map.num_landmarks(), landmarks_before - static_cast<size_t>(removed));
  EXPECT_EQ(result->observations_after, result->observations_before - result->observations_removed);
  EXPECT_EQ(result->observations_after, static_cast<int64_t>(map.num_observations()));
}

TEST(KeyframingTest, OptionsAreValidated) {
  KeyframingOptions options;
  options.kf_distance_m = 0.0;
  EXPECT_EQ(options.Validate().message(), "kf_distance_m: expected > 0, got 0.000000");
  options = {};
  options.kf_min_landmark_observations = -1;
  EXPECT_EQ(options.Validate().message(), "kf_min_landmark_observations: expected >= 0, got -1");
  options = {};
  options.kf_every_nth = 0;
  EXPECT_FALSE(options.Validate().ok());
  map::Map map;
  EXPECT_FALSE(KeyframeMap(&map, options).ok());
}

TEST(KeyframingTest, MergingKeepsImuSamplesComposesOdometryAndKeepsLandmarks) {
  map::IdGenerator ids(7);
  testing::SyntheticMapOptions synthetic_options;
  synthetic_options.vertices_per_mission = 80;
  synthetic_options.vertex_spacing_m = 0.1;
  auto synthetic = testing::BuildSyntheticMap(synthetic_options, &ids);
  map::Map& map = synthetic.map;
  const map::MissionId mission = map.mission_ids()[0];
  const std::vector<map::VertexId> before_order = map.MissionVertices(mission);
  std::vector<core::TimeNs> imu_times;
  for (size_t i = 0; i + 1 < before_order.size(); ++i) {
    for (const auto& s : std::get<map::ImuEdge>(map.edge(map.FindEdge(before_order[i], before_order[i + 1], map::EdgeType::kImu)).data).samples) {
      if (imu_times.empty() || s.t_ns > imu_times.back()) imu_times.push_back(s.t_ns);
    }
  }
  const size_t landmarks_before = map.num_landmarks();
  const size_t observations_before = map.num_observations();
  const std::vector<Keyframe> expected = SelectKeyframes(map, mission, {});
  // What each keyframe observes, keypoint by keypoint.
  std::unordered_map<map::VertexId, std::vector<map::LandmarkId>> kept_links;
  for (const Keyframe& k : expected) kept_links[k.id] = map.vertex(k.id).frames[0].landmark_ids;

  const auto result = KeyframeMap(&map, {});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  ASSERT_TRUE(map::CheckConsistency(map).ok()) << map::CheckConsistency(map).ToString();
  const std::vector<map::VertexId>& after = map.MissionVertices(mission);
  ASSERT_EQ(after.size(), expected.size());
  EXPECT_LT(after.size(), before_order.size());
  for (size_t k = 0; k < after.size(); ++k) {
    EXPECT_EQ(after[k], expected[k].id);
    EXPECT_EQ(map.vertex(after[k]).frames[0].landmark_ids, kept_links[after[k]]);  // untouched
  }
  EXPECT_EQ(result->vertices_after, static_cast<int64_t>(after.size()));
  EXPECT_EQ(result->observations_removed, static_cast<int64_t>(observations_before - map.num_observations()));
  EXPECT_EQ(map.num_landmarks(), landmarks_before - static_cast<size_t>(result->landmarks_removed));

  std::vector<core::TimeNs> merged_times;
  for (size_t i = 0; i + 1 < after.size(); ++i) {
    const map::EdgeId imu = map.FindEdge(after[i], after[i + 1], map::EdgeType::kImu);
    ASSERT_TRUE(imu.valid());
    for (const auto& s : std::get<map::ImuEdge>(map.edge(imu).data).samples) {
      if (merged_times.empty() || s.t_ns > merged_times.back()) merged_times.push_back(s.t_ns);
    }
    const map::EdgeId rel = map.FindEdge(after[i], after[i + 1], map::EdgeType::kRelativePose);
    ASSERT_TRUE(rel.valid());
    const core::SE3 expected_T = map.vertex(after[i]).T_M_I.Inverse() * map.vertex(after[i + 1]).T_M_I;
    EXPECT_TRUE(testing::PosesNear(std::get<map::RelativePoseEdge>(map.edge(rel).data).T_A_B, expected_T, 1e-9, 1e-9));
  }
  EXPECT_EQ(merged_times, imu_times);  // every sample, once
  EXPECT_EQ(map.num_edges(), 2 * (after.size() - 1));
}

TEST(KeyframingTest, ComposedCovarianceMatchesSampledComposition) {
  // Two links with covariance: the merged covariance equals Ad(T_BC^-1) C_AB Ad^T + C_BC.
  map::IdGenerator ids(8);
  std::vector<core::SE3> poses = {core::SE3(), core::SE3(core::ExpSO3(Eigen::Vector3d(0, 0, 0.3)), Eigen::Vector3d(0.1, 0, 0)),
                                  core::SE3(core::ExpSO3(Eigen::Vector3d(0, 0.1, 0.4)), Eigen::Vector3d(2.0, 0.5, 0))};
  auto h = BuildHandMap(poses, {Range(0, 30), Range(0, 30), Range(0, 30)}, Wall(30), &ids);
  const map::EdgeId e01 = h.map.FindEdge(h.vertices[0], h.vertices[1], map::EdgeType::kRelativePose);
  const map::EdgeId e12 = h.map.FindEdge(h.vertices[1], h.vertices[2], map::EdgeType::kRelativePose);
  core::Matrix6d c01 = core::Matrix6d::Identity() * 1e-4;
  c01(0, 0) = 4e-4;
  std::get<map::RelativePoseEdge>(h.map.MutableEdge(e01).data).covariance = c01;
  const core::SE3 T12 = std::get<map::RelativePoseEdge>(h.map.edge(e12).data).T_A_B;
  const core::Matrix6d c12 = std::get<map::RelativePoseEdge>(h.map.edge(e12).data).covariance;
  ASSERT_TRUE(KeyframeMap(&h.map, {}).ok());
  ASSERT_EQ(h.map.num_vertices(), 2u);  // vertex 1 dropped (0.1 m, 17 deg), vertex 2 is the last
  const auto& merged = std::get<map::RelativePoseEdge>(h.map.edge(h.map.FindEdge(h.vertices[0], h.vertices[2], map::EdgeType::kRelativePose)).data);
  // Truth by sampling: T_02 = T_01 Exp(a) T_12 Exp(b), a ~ N(0, c01), b ~ N(0, c12); the sample
  // covariance of Log(T_02_hat^-1 T_02) must match the first-order propagation.
  const core::SE3 T01 = poses[0].Inverse() * poses[1];
  const core::SE3 T02_hat = T01 * T12;
  const Eigen::LLT<core::Matrix6d> L01(c01), L12(c12);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss;
  auto sample = [&](const Eigen::LLT<core::Matrix6d>& L) {
    core::Vector6d z;
    for (int k = 0; k < 6; ++k) z[k] = gauss(rng);
    return core::Vector6d(L.matrixL() * z);
  };
  core::Matrix6d sampled = core::Matrix6d::Zero();
  const int n = 40000;
  for (int k = 0; k < n; ++k) {
    const core::Vector6d xi = (T02_hat.Inverse() * (T01 * core::SE3::Exp(sample(L01)) * T12 * core::SE3::Exp(sample(L12)))).Log();
    sampled += xi * xi.transpose() / n;
  }
  EXPECT_LT((merged.covariance - sampled).norm(), 0.03 * sampled.norm())
      << "propagated\n" << merged.covariance << "\nsampled\n" << sampled;
  // The second link's rotation moves the first link's x variance into the merged y.
  EXPECT_GT(merged.covariance(1, 1), 1.5e-4);
}

}  // namespace
}  // namespace longmap::keyframing
