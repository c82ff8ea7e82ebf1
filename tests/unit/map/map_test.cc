// The map container: ids, both halves of the observation relation, indices and queries.

#include "shared/map/map.h"

#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "shared/map/consistency.h"
#include "tests/unit/map/synthetic_map.h"

namespace longmap::map {
namespace {

TEST(IdTest, HexRoundTripAndInvalid) {
  const VertexId id(0x0123456789abcdefULL, 0xfedcba9876543210ULL);
  EXPECT_EQ(id.Hex(), "0123456789abcdeffedcba9876543210");
  const auto parsed = VertexId::FromHex(id.Hex());
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(*parsed, id);
  EXPECT_FALSE(VertexId().valid());
  EXPECT_EQ(VertexId::FromHex("12").status().message(), "id '12': expected 32 hex digits");
  EXPECT_FALSE(VertexId::FromHex("0123456789abcdeffedcba987654321g").ok());
}

TEST(IdTest, GeneratorsAreDeterministicPerSeedAndDistinctAcrossSeeds) {
  IdGenerator a(7), b(7), c(8);
  std::set<std::pair<uint64_t, uint64_t>> seen;
  for (int i = 0; i < 10000; ++i) {
    const LandmarkId x = a.Next<LandmarkId>();
    EXPECT_EQ(x, b.Next<LandmarkId>());
    EXPECT_TRUE(seen.insert({x.hi(), x.lo()}).second);
  }
  EXPECT_EQ(seen.size(), 10000u);
  EXPECT_NE(IdGenerator(7).Next<LandmarkId>(), c.Next<LandmarkId>());
  IdGenerator e1 = IdGenerator::FromEntropy(), e2 = IdGenerator::FromEntropy();
  EXPECT_NE(e1.Next<MissionId>(), e2.Next<MissionId>());
}

class MapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Mission m;
    m.id = mission_ = ids_.Next<MissionId>();
    m.rig = testing::MakeTestRig(1);
    ASSERT_TRUE(map_.AddMission(m).ok());
    for (int i = 0; i < 3; ++i) {
      Landmark l;
      l.id = landmarks_[i] = ids_.Next<LandmarkId>();
      l.mission_id = mission_;
      ASSERT_TRUE(map_.AddLandmark(l).ok());
    }
  }
  // A vertex at t_ns with `n` keypoints observing nothing.
  VertexId AddVertex(core::TimeNs t_ns, int n) {
    Vertex v;
    v.id = ids_.Next<VertexId>();
    v.mission_id = mission_;
    v.t_ns = t_ns;
    v.frames.resize(1);
    const uint8_t descriptor[kDescriptorBytes] = {};
    for (int k = 0; k < n; ++k) v.frames[0].AddKeypoint(Keypoint{}, descriptor);
    const VertexId id = v.id;
    EXPECT_TRUE(map_.AddVertex(std::move(v)).ok());
    return id;
  }

  IdGenerator ids_{42};
  Map map_;
  MissionId mission_;
  LandmarkId landmarks_[3];
};

TEST_F(MapTest, VerticesAreKeptInTimeOrderWhateverTheInsertionOrder) {
  const VertexId b = AddVertex(200, 0);
  const VertexId a = AddVertex(100, 0);
  const VertexId c = AddVertex(300, 0);
  EXPECT_EQ(map_.MissionVertices(mission_), (std::vector<VertexId>{a, b, c}));
  EXPECT_EQ(map_.NextVertex(a), b);
  EXPECT_EQ(map_.NextVertex(c), VertexId());
  EXPECT_EQ(map_.PreviousVertex(b), a);
  EXPECT_EQ(map_.PreviousVertex(a), VertexId());
  Vertex duplicate_time;
  duplicate_time.id = ids_.Next<VertexId>();
  duplicate_time.mission_id = mission_;
  duplicate_time.t_ns = 200;
  duplicate_time.frames.resize(1);
  EXPECT_FALSE(map_.AddVertex(duplicate_time).ok());
  EXPECT_EQ(map_.num_vertices(), 3u);
}

TEST_F(MapTest, RejectsBadVerticesWithoutChangingTheMap) {
  Vertex v;
  v.id = ids_.Next<VertexId>();
  v.mission_id = mission_;
  v.frames.resize(2);  // the rig has one camera
  EXPECT_EQ(map_.AddVertex(v).message(),
            "vertex " + v.id.Hex() + ": 2 frames, but the rig has 1 cameras");
  v.frames.resize(1);
  const uint8_t descriptor[kDescriptorBytes] = {};
  v.frames[0].AddKeypoint(Keypoint{}, descriptor);
  v.frames[0].landmark_ids[0] = ids_.Next<LandmarkId>();  // not in the map
  EXPECT_FALSE(map_.AddVertex(v).ok());
  v.mission_id = ids_.Next<MissionId>();
  EXPECT_FALSE(map_.AddVertex(v).ok());
  EXPECT_EQ(map_.num_vertices(), 0u);
  EXPECT_EQ(map_.num_observations(), 0u);
}

TEST_F(MapTest, ObservationsKeepBothLinksInStep) {
  const VertexId a = AddVertex(100, 3);
  const VertexId b = AddVertex(200, 2);
  ASSERT_TRUE(map_.AddObservation(landmarks_[0], {a, 0, 0}).ok());
  ASSERT_TRUE(map_.AddObservation(landmarks_[1], {a, 0, 1}).ok());
  ASSERT_TRUE(map_.AddObservation(landmarks_[0], {a, 0, 2}).ok());  // twice by one vertex
  ASSERT_TRUE(map_.AddObservation(landmarks_[0], {b, 0, 0}).ok());
  ASSERT_TRUE(map_.AddObservation(landmarks_[2], {b, 0, 1}).ok());
  EXPECT_FALSE(map_.AddObservation(landmarks_[2], {b, 0, 1}).ok());  // already linked
  EXPECT_FALSE(map_.AddObservation(landmarks_[2], {b, 0, 5}).ok());  // no such keypoint
  EXPECT_EQ(map_.num_observations(), 5u);
  EXPECT_EQ(map_.LandmarksSeenBy(a), (std::vector<LandmarkId>{landmarks_[0], landmarks_[1]}));
  EXPECT_EQ(map_.VerticesSeeing(landmarks_[0]), (std::vector<VertexId>{a, b}));
  EXPECT_EQ(map_.CommonLandmarkCount(a, b), 1);
  EXPECT_EQ(map_.Covisibility(a), (std::unordered_map<VertexId, int>{{b, 1}}));
  EXPECT_TRUE(CheckConsistency(map_).ok());

  ASSERT_TRUE(map_.RemoveObservation({a, 0, 2}).ok());
  EXPECT_EQ(map_.landmark(landmarks_[0]).observations.size(), 2u);
  EXPECT_FALSE(map_.vertex(a).frames[0].landmark_ids[2].valid());
  ASSERT_TRUE(map_.RemoveLandmark(landmarks_[0]).ok());
  EXPECT_FALSE(map_.vertex(a).frames[0].landmark_ids[0].valid());
  EXPECT_FALSE(map_.vertex(b).frames[0].landmark_ids[0].valid());
  EXPECT_EQ(map_.num_observations(), 2u);
  ASSERT_TRUE(map_.RemoveVertex(b).ok());
  EXPECT_TRUE(map_.landmark(landmarks_[2]).observations.empty());
  EXPECT_EQ(map_.num_observations(), 1u);
  EXPECT_TRUE(CheckConsistency(map_).ok());
}

TEST_F(MapTest, EdgesAreIndexedByVertexAndRemovedWithIt) {
  const VertexId a = AddVertex(100, 0);
  const VertexId b = AddVertex(200, 0);
  Edge e{ids_.Next<EdgeId>(), a, b, ImuEdge{}};
  const EdgeId id = e.id;
  ASSERT_TRUE(map_.AddEdge(e).ok());
  EXPECT_FALSE(map_.AddEdge(e).ok());  // duplicate id
  EXPECT_EQ(map_.FindEdge(a, b, EdgeType::kImu), id);
  EXPECT_EQ(map_.FindEdge(a, b, EdgeType::kRelativePose), EdgeId());
  EXPECT_EQ(map_.VertexEdges(b), std::vector<EdgeId>{id});
  ASSERT_TRUE(map_.RemoveVertex(a).ok());
  EXPECT_FALSE(map_.HasEdge(id));
  EXPECT_TRUE(map_.VertexEdges(b).empty());
}

TEST(SyntheticMapTest, IsConsistentAndStructured) {
  IdGenerator ids(3);
  testing::SyntheticMapOptions options;
  options.num_missions = 2;
  options.num_cameras = 2;
  const testing::SyntheticMap synthetic = testing::BuildSyntheticMap(options, &ids);
  const Map& map = synthetic.map;
  EXPECT_TRUE(CheckConsistency(map).ok()) << CheckConsistency(map).ToString();
  EXPECT_EQ(map.num_missions(), 2u);
  EXPECT_EQ(map.num_vertices(), 120u);
  EXPECT_EQ(map.num_edges(), 2u * 2u * 59u);
  // Every landmark is seen by many vertices (a structured map, not random links).
  size_t min_observers = 1000;
  for (const auto& [id, l] : map.landmarks()) {
    min_observers = std::min(min_observers, map.VerticesSeeing(id).size());
  }
  EXPECT_GE(min_observers, 1u);
  EXPECT_GT(static_cast<double>(map.num_observations()) / map.num_landmarks(), 10.0);
  // Neighbouring vertices share most of what they see.
  const auto& order = map.MissionVertices(map.mission_ids()[0]);
  EXPECT_GT(map.CommonLandmarkCount(order[10], order[11]), 50);
}

}  // namespace
}  // namespace longmap::map
