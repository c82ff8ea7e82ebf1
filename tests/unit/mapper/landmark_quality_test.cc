// Landmark quality marks exactly the landmarks maplab's rules say: one hand-built case per rule.

#include "mapper/landmark_quality/landmark_quality.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/unit/mapper/hand_built_map.h"

namespace longmap::landmark_quality {
namespace {

// The test rig's camera looks along +y of the body with its centre at (-0.11c, 0.02, 0) in I.
// Observers stand on the x axis at the given x (m); the landmark is at (0, depth, 0).
map::LandmarkQuality QualityOf(const std::vector<double>& observer_x, double depth_m,
                               const LandmarkQualityOptions& options = {}) {
  map::IdGenerator ids(1);
  std::vector<core::SE3> poses;
  for (const double x : observer_x) poses.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(x, -0.02, 0));
  const auto h = testing::BuildHandMap(poses, std::vector<std::vector<int>>(poses.size(), {0}),
                                       {Eigen::Vector3d(0, depth_m, 0)}, &ids);
  return EvaluateLandmarkQuality(h.map, h.map.landmark(h.landmarks[0]), options);
}

using Q = map::LandmarkQuality;

// Half the angle subtended at depth d by two observers at +-x: atan(x / d).
double SpreadForAngle(double angle_deg, double depth_m) { return depth_m * std::tan(angle_deg * M_PI / 360.0); }

TEST(LandmarkQualityTest, FewerThanFourObservers) {
  const double x = SpreadForAngle(30.0, 4.0);
  EXPECT_EQ(QualityOf({-x, 0.0, x}, 4.0), Q::kBad);
  EXPECT_EQ(QualityOf({-x, 0.0, 0.5 * x, x}, 4.0), Q::kGood);
}

TEST(LandmarkQualityTest, TooLittleParallax) {
  const double x4 = SpreadForAngle(4.0, 4.0);  // max pairwise angle 4 deg
  const double x6 = SpreadForAngle(6.0, 4.0);
  EXPECT_EQ(QualityOf({-x4, -0.3 * x4, 0.3 * x4, x4}, 4.0), Q::kBad);
  EXPECT_EQ(QualityOf({-x6, -0.3 * x6, 0.3 * x6, x6}, 4.0), Q::kGood);
}

TEST(LandmarkQualityTest, ClosestObserverTooNearOrTooFar) {
  // Distance to the closest observer (the one at x = 0) is the depth itself.
  auto wide = [](double depth) {
    const double x = SpreadForAngle(40.0, depth);
    return std::vector<double>{-x, 0.0, 0.7 * x, x};
  };
  EXPECT_EQ(QualityOf(wide(0.04), 0.04), Q::kBad);
  EXPECT_EQ(QualityOf(wide(0.06), 0.06), Q::kGood);
  EXPECT_EQ(QualityOf(wide(41.0), 41.0), Q::kBad);
  EXPECT_EQ(QualityOf(wide(39.0), 39.0), Q::kGood);
}

TEST(LandmarkQualityTest, BehindACameraIsNegativeAndFails) {
  // 10 m behind the cameras, with plenty of parallax: the signed distance is -10 m < 0.05 m.
  const double x = SpreadForAngle(40.0, 10.0);
  EXPECT_EQ(QualityOf({-x, 0.0, 0.7 * x, x}, -10.0), Q::kBad);
  EXPECT_EQ(QualityOf({-x, 0.0, 0.7 * x, x}, 10.0), Q::kGood);
}

TEST(LandmarkQualityTest, ThresholdsAreOptionsAndUpdateSetsAndRemoves) {
  const double x = SpreadForAngle(30.0, 4.0);
  LandmarkQualityOptions two;
  two.min_observers = 2;
  EXPECT_EQ(QualityOf({-x, x}, 4.0, two), Q::kGood);

  map::IdGenerator ids(2);
  std::vector<core::SE3> poses;
  for (const double px : {-x, 0.0, x}) poses.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(px, -0.02, 0));
  // Landmark 0 seen by all three vertices, landmark 1 only by two.
  auto h = testing::BuildHandMap(poses, {{0, 1}, {0}, {0, 1}}, {Eigen::Vector3d(0, 4, 0), Eigen::Vector3d(0.2, 4, 0)}, &ids);
  LandmarkQualityOptions three;
  three.min_observers = 3;
  const auto result = UpdateLandmarkQuality(&h.map, three);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->good, 1);
  EXPECT_EQ(result->bad, 1);
  EXPECT_EQ(h.map.landmark(h.landmarks[0]).quality, Q::kGood);
  EXPECT_EQ(h.map.landmark(h.landmarks[1]).quality, Q::kBad);
  const auto removed = UpdateLandmarkQuality(&h.map, three, /*remove_bad=*/true);
  ASSERT_TRUE(removed.ok());
  EXPECT_EQ(removed->removed, 1);
  EXPECT_FALSE(h.map.HasLandmark(h.landmarks[1]));
  EXPECT_EQ(h.map.num_observations(), 3u);

  LandmarkQualityOptions invalid;
  invalid.min_distance_m = 50.0;
  EXPECT_FALSE(UpdateLandmarkQuality(&h.map, invalid).ok());
}

}  // namespace
}  // namespace longmap::landmark_quality
