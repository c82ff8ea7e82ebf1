// Joining maps: missions side by side, nothing renumbered, collisions rejected before any change.

#include "mapper/join/join.h"

#include <gtest/gtest.h>

#include "shared/map/consistency.h"
#include "tests/unit/map/synthetic_map.h"

namespace longmap::join {
namespace {

TEST(JoinTest, JoinedMapHoldsBothAndPassesCheck) {
  map::IdGenerator robot_a(1), robot_b(2);  // two sessions, two generators
  testing::SyntheticMapOptions options;
  options.vertices_per_mission = 15;
  map::Map a = testing::BuildSyntheticMap(options, &robot_a).map;
  options.num_missions = 2;
  options.seed = 9;
  map::Map b = testing::BuildSyntheticMap(options, &robot_b).map;
  const size_t vertices = a.num_vertices() + b.num_vertices();
  const size_t landmarks = a.num_landmarks() + b.num_landmarks();
  const size_t observations = a.num_observations() + b.num_observations();
  const size_t edges = a.num_edges() + b.num_edges();
  std::vector<map::MissionId> missions = a.mission_ids();
  missions.insert(missions.end(), b.mission_ids().begin(), b.mission_ids().end());

  ASSERT_TRUE(JoinMaps(std::move(b), &a).ok());
  EXPECT_TRUE(map::CheckConsistency(a).ok()) << map::CheckConsistency(a).ToString();
  EXPECT_EQ(a.mission_ids(), missions);
  EXPECT_EQ(a.num_vertices(), vertices);
  EXPECT_EQ(a.num_landmarks(), landmarks);
  EXPECT_EQ(a.num_observations(), observations);
  EXPECT_EQ(a.num_edges(), edges);
}

TEST(JoinTest, ACollidingIdIsRejectedAndTheTargetUnchanged) {
  map::IdGenerator same_seed_1(5), same_seed_2(5);  // a misuse: both draw the same ids
  testing::SyntheticMapOptions options;
  options.vertices_per_mission = 5;
  map::Map a = testing::BuildSyntheticMap(options, &same_seed_1).map;
  map::Map b = testing::BuildSyntheticMap(options, &same_seed_2).map;
  const size_t vertices = a.num_vertices();
  const core::Status status = JoinMaps(std::move(b), &a);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "mission id " + a.mission_ids()[0].Hex() + " is in both maps");
  EXPECT_EQ(a.num_vertices(), vertices);
  EXPECT_EQ(a.num_missions(), 1u);
}

}  // namespace
}  // namespace longmap::join
