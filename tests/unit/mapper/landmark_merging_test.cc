#include <map>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "mapper/synthetic/synthetic_sessions.h"
#include "mapper/landmark_merging/landmark_merging.h"
#include "mapper/loop_closure/loop_detection.h"
#include "shared/map/consistency.h"

namespace longmap::landmark_merging {
namespace {

// Two overlapping missions with their true base frames (G = W), known.
synthetic::SyntheticSessions AlignedSessions(uint64_t seed) {
  synthetic::SyntheticSessionsOptions options;
  options.sessions = {{0.0, 0.4, 0.0, {0, 0, 0}}, {0.1, 0.4, 0.9, {2.0, -1.0, 0.0}}};
  options.seed = seed;
  map::IdGenerator ids(seed);
  auto sessions = synthetic::BuildSyntheticSessions(options, &ids);
  LONGMAP_CHECK(sessions.ok(), sessions.status().ToString());
  for (const map::MissionId& m : sessions->missions) {
    sessions->map.MutableMission(m).T_G_M = sessions->true_T_W_M.at(m);
    sessions->map.MutableMission(m).base_frame_known = true;
  }
  return std::move(sessions).value();
}

// Every landmark's observing keypoints carry the world point index as track id: a correct merge
// never mixes two world points.
void ExpectOneWorldPointPerLandmark(const map::Map& map) {
  for (const auto& [id, landmark] : map.landmarks()) {
    std::set<int64_t> tracks;
    for (const map::Observation& o : landmark.observations) {
      tracks.insert(map.vertex(o.vertex_id).frames[o.camera_index].track_ids[o.keypoint_index]);
    }
    EXPECT_EQ(tracks.size(), 1u) << "landmark " << id.Hex();
  }
}

TEST(LandmarkMergingTest, MergesDetectedMatchesAndLosesNoObservation) {
  synthetic::SyntheticSessions sessions = AlignedSessions(31);
  map::Map& map = sessions.map;
  const size_t observations_before = map.num_observations();
  const size_t landmarks_before = map.num_landmarks();
  auto detection = loop_closure::DetectLoopClosures(map, loop_closure::LoopDetectionOptions{});
  ASSERT_TRUE(detection.ok()) << detection.status().ToString();
  ASSERT_GT(detection->landmark_matches.size(), 50u);

  auto report = MergeLandmarks(&map, detection->landmark_matches, LandmarkMergingOptions{});
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(map.num_observations(), observations_before);
  EXPECT_EQ(map.num_landmarks() + static_cast<size_t>(report->landmarks_merged), landmarks_before);
  EXPECT_GT(report->landmarks_merged, 50);
  EXPECT_GT(report->across_missions, 0);
  EXPECT_EQ(report->rejected_distance, 0);
  EXPECT_TRUE(map::CheckConsistency(map).ok()) << map::CheckConsistency(map).ToString();
  ExpectOneWorldPointPerLandmark(map);
  // A merged landmark is observed from both missions.
  int two_mission_landmarks = 0;
  for (const auto& [id, landmark] : map.landmarks()) {
    std::set<map::MissionId> observers;
    for (const map::Observation& o : landmark.observations) observers.insert(map.vertex(o.vertex_id).mission_id);
    two_mission_landmarks += observers.size() == 2 ? 1 : 0;
  }
  EXPECT_GT(two_mission_landmarks, 50);
}

TEST(LandmarkMergingTest, CrossMissionMergeReExpressesThePositionInTheKeptFrame) {
  synthetic::SyntheticSessions sessions = AlignedSessions(32);
  map::Map& map = sessions.map;
  // Ground-truth matches: landmarks of the two missions on the same world point, first such pair.
  std::map<int, map::LandmarkId> of_mission0;
  for (const auto& [id, l] : map.landmarks()) {
    if (l.mission_id == sessions.missions[0]) of_mission0[sessions.world_point.at(id)] = id;
  }
  loop_closure::LandmarkMatch match;
  for (const auto& [id, l] : map.landmarks()) {
    if (l.mission_id != sessions.missions[1]) continue;
    const auto it = of_mission0.find(sessions.world_point.at(id));
    if (it != of_mission0.end()) {
      match = {id, it->second};
      break;
    }
  }
  ASSERT_TRUE(match.query.valid());
  const map::Landmark a = map.landmark(match.query);
  const map::Landmark b = map.landmark(match.matched);
  const map::Landmark& kept_before =
      a.observations.size() > b.observations.size() ||
              (a.observations.size() == b.observations.size() && a.id < b.id)
          ? a
          : b;
  // By hand: the observation-weighted mean of the two G positions, in the kept mission's frame.
  const double wa = static_cast<double>(a.observations.size());
  const double wb = static_cast<double>(b.observations.size());
  const Eigen::Vector3d p_G_mean = (wa * map.LandmarkPositionInGlobal(a.id) + wb * map.LandmarkPositionInGlobal(b.id)) /
                                   (wa + wb);
  const Eigen::Vector3d expected_p_M = map.mission(kept_before.mission_id).T_G_M.Inverse() * p_G_mean;

  const loop_closure::LandmarkMatch matches[] = {match};
  auto report = MergeLandmarks(&map, matches, LandmarkMergingOptions{});
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->landmarks_merged, 1);
  EXPECT_EQ(report->across_missions, 1);
  EXPECT_EQ(report->observations_moved,
            static_cast<int64_t>((kept_before.id == a.id ? b : a).observations.size()));
  ASSERT_TRUE(map.HasLandmark(kept_before.id));
  EXPECT_FALSE(map.HasLandmark(kept_before.id == a.id ? b.id : a.id));
  const map::Landmark& merged = map.landmark(kept_before.id);
  EXPECT_EQ(merged.mission_id, kept_before.mission_id);
  EXPECT_LT((merged.p_M - expected_p_M).norm(), 1e-9);
  EXPECT_EQ(merged.observations.size(), a.observations.size() + b.observations.size());
  EXPECT_TRUE(map::CheckConsistency(map).ok());
}

TEST(LandmarkMergingTest, DistantAndMissingMatchesAreRejected) {
  synthetic::SyntheticSessions sessions = AlignedSessions(33);
  map::Map& map = sessions.map;
  // Two landmarks of different world points far apart, and one id that does not exist.
  map::LandmarkId first, far;
  for (const auto& [id, l] : map.landmarks()) {
    if (!first.valid()) {
      first = id;
    } else if ((sessions.p_W.at(id) - sessions.p_W.at(first)).norm() > 5.0) {
      far = id;
      break;
    }
  }
  ASSERT_TRUE(far.valid());
  map::IdGenerator ids(1);
  const loop_closure::LandmarkMatch matches[] = {{first, far}, {first, ids.Next<map::LandmarkId>()}, {first, first}};
  const size_t landmarks_before = map.num_landmarks();
  auto report = MergeLandmarks(&map, matches, LandmarkMergingOptions{});
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->rejected_distance, 1);
  EXPECT_EQ(report->rejected_missing, 2);
  EXPECT_EQ(report->landmarks_merged, 0);
  EXPECT_EQ(map.num_landmarks(), landmarks_before);
}

TEST(LandmarkMergingTest, InvalidOptionsNameTheField) {
  LandmarkMergingOptions options;
  options.max_distance_m = -1.0;
  map::Map map;
  const auto report = MergeLandmarks(&map, {}, options);
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.status().message(), "landmark merging: max_distance_m -1: expected > 0");
}

}  // namespace
}  // namespace longmap::landmark_merging
