// CheckConsistency catches each kind of planted inconsistency, naming it.

#include "shared/map/consistency.h"

#include <limits>

#include <gtest/gtest.h>

#include "tests/unit/map/synthetic_map.h"

namespace longmap::map {
namespace {

class ConsistencyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::SyntheticMapOptions options;
    options.vertices_per_mission = 12;
    options.landmarks_per_m = 10.0;
    synthetic_ = testing::BuildSyntheticMap(options, &ids_);
    ASSERT_TRUE(CheckConsistency(map()).ok());
    const auto& order = map().MissionVertices(map().mission_ids()[0]);
    first_ = order[0];
    second_ = order[1];
    third_ = order[2];
    // A keypoint of the first vertex that observes a landmark.
    const VisualFrame& f = map().vertex(first_).frames[0];
    for (size_t k = 0; k < f.size(); ++k) {
      if (f.landmark_ids[k].valid()) {
        observed_keypoint_ = static_cast<int>(k);
        observed_landmark_ = f.landmark_ids[k];
        break;
      }
    }
    ASSERT_GE(observed_keypoint_, 0);
  }
  Map& map() { return synthetic_.map; }
  // Expects the check to fail with a message containing `text`.
  void ExpectInconsistent(const std::string& text) {
    const core::Status status = CheckConsistency(map());
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.code(), core::StatusCode::kCorrupt);
    EXPECT_NE(status.message().find(text), std::string::npos) << status.message();
  }

  IdGenerator ids_{5};
  testing::SyntheticMap synthetic_;
  VertexId first_, second_, third_;
  int observed_keypoint_ = -1;
  LandmarkId observed_landmark_;
};

TEST_F(ConsistencyTest, ForwardLinkWithoutBacklink) {
  map().MutableLandmark(observed_landmark_).observations.clear();
  ExpectInconsistent("which has no backlink to it");
}

TEST_F(ConsistencyTest, BacklinkWithoutForwardLink) {
  map().MutableVertex(first_).frames[0].landmark_ids[observed_keypoint_] = LandmarkId();
  ExpectInconsistent("the keypoint observes no landmark");
}

TEST_F(ConsistencyTest, DuplicatedBacklink) {
  Landmark& l = map().MutableLandmark(observed_landmark_);
  l.observations.push_back(l.observations.front());
  ExpectInconsistent("a backlink is duplicated");
}

TEST_F(ConsistencyTest, BacklinkToMissingVertexOrKeypoint) {
  Landmark& l = map().MutableLandmark(observed_landmark_);
  l.observations.push_back({ids_.Next<VertexId>(), 0, 0});
  ExpectInconsistent("no such vertex");
  l.observations.back() = {first_, 0, 100000};
  ExpectInconsistent("no such keypoint");
}

TEST_F(ConsistencyTest, DanglingLandmarkId) {
  map().MutableVertex(first_).frames[0].landmark_ids[observed_keypoint_] = ids_.Next<LandmarkId>();
  ExpectInconsistent("observes missing landmark");
}

TEST_F(ConsistencyTest, NonFiniteNumbers) {
  map().MutableVertex(second_).v_M.x() = std::numeric_limits<double>::quiet_NaN();
  ExpectInconsistent("pose, velocity or bias is not finite");
  map().MutableVertex(second_).v_M.x() = 0.0;
  map().MutableLandmark(observed_landmark_).p_M.z() = std::numeric_limits<double>::infinity();
  ExpectInconsistent("position is not finite");
  map().MutableLandmark(observed_landmark_).p_M.z() = 0.0;
  map().MutableVertex(second_).frames[0].keypoints[0].uncertainty_px = 0.0;
  ExpectInconsistent("non-positive uncertainty");
}

TEST_F(ConsistencyTest, MismatchedFrameVectors) {
  map().MutableVertex(second_).frames[0].descriptors.pop_back();
  ExpectInconsistent("counts disagree");
}

TEST_F(ConsistencyTest, ImuEdgeBetweenNonConsecutiveVertices) {
  Edge e{ids_.Next<EdgeId>(), first_, third_, ImuEdge{}};
  ASSERT_TRUE(map().AddEdge(e).ok());
  ExpectInconsistent("are not consecutive vertices of one mission");
}

TEST_F(ConsistencyTest, ImuSamplesOutsideTheEdgeOrUnordered) {
  const EdgeId id = map().FindEdge(first_, second_, EdgeType::kImu);
  ASSERT_TRUE(id.valid());
  auto& samples = std::get<ImuEdge>(map().MutableEdge(id).data).samples;
  std::swap(samples[1], samples[2]);
  ExpectInconsistent("timestamps not strictly increasing");
  std::swap(samples[1], samples[2]);
  samples.back().t_ns += 1;
  ExpectInconsistent("outside [");
}

TEST_F(ConsistencyTest, LoopClosureSwitchVariableOutOfRange) {
  LoopClosureEdge lc;
  lc.switch_variable = 1.5;
  ASSERT_TRUE(map().AddEdge(Edge{ids_.Next<EdgeId>(), first_, third_, lc}).ok());
  ExpectInconsistent("outside [0, 1]");
}

TEST_F(ConsistencyTest, VertexMovedToAnotherMissionOrOutOfTimeOrder) {
  map().MutableVertex(second_).t_ns = map().vertex(third_).t_ns + 1;
  ExpectInconsistent("t_ns not after the previous vertex");
  map().MutableVertex(second_).t_ns = map().vertex(first_).t_ns + 1;
  map().MutableVertex(second_).mission_id = ids_.Next<MissionId>();
  ExpectInconsistent("is listed under mission");
}

TEST_F(ConsistencyTest, LandmarkOfMissingMission) {
  map().MutableLandmark(observed_landmark_).mission_id = ids_.Next<MissionId>();
  ExpectInconsistent("landmark " + observed_landmark_.Hex() + ": no mission");
}

}  // namespace
}  // namespace longmap::map
