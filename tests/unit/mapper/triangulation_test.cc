// Retriangulation recovers known landmark positions from noisy observations.

#include "mapper/triangulation/triangulation.h"

#include <random>

#include <gtest/gtest.h>

#include "shared/map/consistency.h"
#include "tests/unit/map/synthetic_map.h"

namespace longmap::triangulation {
namespace {

TEST(TriangulateRaysTest, ExactIntersectionAndDegenerateRays) {
  const Eigen::Vector3d X(1.0, 2.0, 5.0);
  std::vector<Eigen::Vector3d> centres = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0.5}};
  std::vector<Eigen::Vector3d> bearings;
  for (const auto& c : centres) bearings.push_back((X - c).normalized());
  const auto triangulated = TriangulateRays(centres, bearings);
  ASSERT_TRUE(triangulated.has_value());
  EXPECT_LT((*triangulated - X).norm(), 1e-12);
  // Parallel rays (no baseline angle) and a single ray are rejected.
  EXPECT_FALSE(TriangulateRays({{0, 0, 0}, {0, 0, 1}}, {{0, 0, 1}, {0, 0, 1}}).has_value());
  EXPECT_FALSE(TriangulateRays({{0, 0, 0}}, {{0, 0, 1}}).has_value());
}

TEST(RetriangulationTest, RecoversTruePositionsFromNoisyObservations) {
  map::IdGenerator ids(21);
  testing::SyntheticMapOptions options;
  options.vertices_per_mission = 40;
  options.vertex_spacing_m = 0.25;
  options.num_cameras = 2;
  options.pixel_noise_px = 0.5;
  options.landmark_position_noise_m = 0.5;  // the stored positions start far from the truth
  testing::SyntheticMap synthetic = testing::BuildSyntheticMap(options, &ids);
  map::Map& map = synthetic.map;

  double error_before_m = 0.0;
  for (const auto& [id, l] : map.landmarks()) error_before_m += (l.p_M - synthetic.true_p_M.at(id)).norm();
  error_before_m /= map.num_landmarks();
  EXPECT_GT(error_before_m, 0.5);

  const auto result = RetriangulateLandmarks(&map, {});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(map::CheckConsistency(map).ok());
  EXPECT_EQ(result->triangulated + result->failed, static_cast<int64_t>(map.num_landmarks()));
  EXPECT_EQ(result->good + result->bad, static_cast<int64_t>(map.num_landmarks()));
  EXPECT_GT(result->good, static_cast<int64_t>(map.num_landmarks() / 2));
  // 0.5 px noise on >= 4 well-spread rays: the reprojection error is about the noise.
  EXPECT_LT(result->mean_reprojection_error_px, 0.8);

  // Every good landmark is back near the truth. The worst good one is 5 m away with the minimum
  // 5 deg of parallax: depth sigma ~ d * (sigma_px / f) / sin(parallax) = 5 * (0.5 / 458) / 0.087
  // ~ 6 cm, so 4 sigma bounds the worst; the mean is far smaller (most have 20+ deg).
  const double max_error_good_m = 0.25;
  double sum_error_m = 0.0;
  int good = 0;
  for (const auto& [id, l] : map.landmarks()) {
    if (l.quality != map::LandmarkQuality::kGood) continue;
    const double error = (l.p_M - synthetic.true_p_M.at(id)).norm();
    EXPECT_LT(error, max_error_good_m) << "landmark " << id.Hex() << " with " << l.observations.size() << " observations";
    sum_error_m += error;
    ++good;
  }
  ASSERT_GT(good, 0);
  EXPECT_LT(sum_error_m / good, 0.03);
}

TEST(RetriangulationTest, WithoutNoiseIsExact) {
  map::IdGenerator ids(22);
  testing::SyntheticMapOptions options;
  options.vertices_per_mission = 20;
  options.landmark_position_noise_m = 0.3;
  testing::SyntheticMap synthetic = testing::BuildSyntheticMap(options, &ids);
  ASSERT_TRUE(RetriangulateLandmarks(&synthetic.map, {}).ok());
  for (const auto& [id, l] : synthetic.map.landmarks()) {
    if (l.quality != map::LandmarkQuality::kGood) continue;
    EXPECT_LT((l.p_M - synthetic.true_p_M.at(id)).norm(), 1e-6);
  }
}

TEST(RetriangulationTest, InvalidOptionsAreRejected) {
  TriangulationOptions options;
  options.min_observations = 1;
  map::Map map;
  EXPECT_EQ(RetriangulateLandmarks(&map, options).status().message(), "min_observations: expected >= 2, got 1");
}

}  // namespace
}  // namespace longmap::triangulation
