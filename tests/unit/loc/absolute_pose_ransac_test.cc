#include "shared/loc/absolute_pose_ransac.h"

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/pose_matchers.h"

namespace longmap::loc {
namespace {

constexpr double kFocalPx = 460.0;

struct Matches {
  core::SE3 T_G_C;
  std::vector<Eigen::Vector3d> bearings_C;
  std::vector<Eigen::Vector3d> points_G;
  std::vector<bool> is_inlier;
};

// n correspondences, a fraction of them outliers (a random world point for the bearing). Rays up
// to max_angle_deg off the optical axis, with noise of `pixel_noise` px at the focal length.
Matches MakeMatches(int n, double outlier_fraction, double max_angle_deg, double pixel_noise,
                    uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, pixel_noise / kFocalPx);
  Matches m;
  m.T_G_C = core::SE3::Exp((core::Vector6d() << 12.0, -3.0, 1.5, 0.1, 0.4, -2.0).finished());
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d ray;
    do {
      ray = Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
    } while (std::acos(ray.z()) > max_angle_deg * M_PI / 180.0);
    const Eigen::Vector3d p_C = (3.0 + 25.0 * u(rng)) * ray;
    const bool outlier = u(rng) < outlier_fraction;
    Eigen::Vector3d p_G = m.T_G_C * p_C;
    if (outlier) p_G += Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 30.0;
    const Eigen::Vector3d t1 = ray.unitOrthogonal();
    const Eigen::Vector3d t2 = ray.cross(t1);
    m.bearings_C.push_back((ray + noise(rng) * t1 + noise(rng) * t2).normalized());
    m.points_G.push_back(p_G);
    m.is_inlier.push_back(!outlier);
  }
  return m;
}

void ExpectRecovers(const Matches& m) {
  AbsolutePoseRansacOptions options;
  options.focal_length_px = kFocalPx;
  const AbsolutePoseResult result = EstimateAbsolutePose(m.bearings_C, m.points_G, {}, options);
  ASSERT_EQ(result.outcome, PoseOutcome::kAccepted) << PoseOutcomeName(result.outcome);
  EXPECT_TRUE(testing::PosesNear(result.T_G_C, m.T_G_C, 0.03, 0.002));
  const int true_inliers = static_cast<int>(std::count(m.is_inlier.begin(), m.is_inlier.end(), true));
  int wrong = 0;
  for (uint32_t i : result.inliers) wrong += !m.is_inlier[i];
  // Outliers are random points: almost none falls within 2 px by chance.
  EXPECT_LE(wrong, 2);
  EXPECT_GE(static_cast<int>(result.inliers.size()), 0.95 * true_inliers);
  EXPECT_TRUE(result.covariance_valid);
  EXPECT_GT(result.covariance.diagonal().minCoeff(), 0.0);
  EXPECT_LT(result.iterations, options.max_iterations);  // adaptive stop
}

TEST(AbsolutePoseRansacTest, RecoversAKnownPoseWithHalfOutliers) {
  ExpectRecovers(MakeMatches(200, 0.5, 40.0, 0.5, 1));
}

TEST(AbsolutePoseRansacTest, RecoversAKnownPoseFromFisheyeBearings) {
  // Rays up to 100 degrees off axis (a 200-degree fisheye), half outliers.
  ExpectRecovers(MakeMatches(200, 0.5, 100.0, 0.5, 2));
}

TEST(AbsolutePoseRansacTest, IsDeterministicForAGivenSeed) {
  const Matches m = MakeMatches(150, 0.5, 40.0, 0.5, 3);
  AbsolutePoseRansacOptions options;
  options.focal_length_px = kFocalPx;
  const AbsolutePoseResult a = EstimateAbsolutePose(m.bearings_C, m.points_G, {}, options);
  const AbsolutePoseResult b = EstimateAbsolutePose(m.bearings_C, m.points_G, {}, options);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.T_G_C.t(), b.T_G_C.t());
}

TEST(AbsolutePoseRansacTest, RejectsPureOutliersAndLowRatios) {
  AbsolutePoseRansacOptions options;
  options.focal_length_px = kFocalPx;
  const Matches junk = MakeMatches(200, 1.0, 40.0, 0.5, 4);
  const AbsolutePoseResult rejected = EstimateAbsolutePose(junk.bearings_C, junk.points_G, {}, options);
  EXPECT_FALSE(rejected.accepted());
  EXPECT_EQ(rejected.outcome, PoseOutcome::kTooFewInliers);

  // 15 % inliers: a pose exists, but the ratio is below 0.2. At 15 % a sample is clean with
  // probability 0.0034, so allow enough iterations to find it.
  const Matches sparse = MakeMatches(300, 0.85, 40.0, 0.5, 5);
  options.max_iterations = 5000;
  const AbsolutePoseResult low = EstimateAbsolutePose(sparse.bearings_C, sparse.points_G, {}, options);
  EXPECT_EQ(low.outcome, PoseOutcome::kLowInlierRatio);
  EXPECT_TRUE(testing::PosesNear(low.T_G_C, sparse.T_G_C, 0.05, 0.005));

  options.max_iterations = 1000;
  const Matches few = MakeMatches(8, 0.0, 40.0, 0.5, 6);
  EXPECT_EQ(EstimateAbsolutePose(few.bearings_C, few.points_G, {}, options).outcome,
            PoseOutcome::kTooFewCorrespondences);
}

TEST(AbsolutePoseRansacTest, CountsAKeypointOnceWhenItHasSeveralCandidates) {
  // Every keypoint has its true landmark and a wrong one: 100 keypoints, 200 correspondences.
  Matches m = MakeMatches(100, 0.0, 40.0, 0.3, 7);
  std::vector<Eigen::Vector3d> bearings, points;
  std::vector<uint32_t> keypoints;
  for (uint32_t i = 0; i < 100; ++i) {
    bearings.push_back(m.bearings_C[i]);
    points.push_back(m.points_G[i]);
    keypoints.push_back(i);
    bearings.push_back(m.bearings_C[i]);
    points.push_back(m.points_G[(i + 37) % 100]);
    keypoints.push_back(i);
  }
  AbsolutePoseRansacOptions options;
  options.focal_length_px = kFocalPx;
  const AbsolutePoseResult result = EstimateAbsolutePose(bearings, points, keypoints, options);
  ASSERT_TRUE(result.accepted());
  EXPECT_EQ(result.num_keypoints, 100);
  EXPECT_EQ(result.inliers.size(), 100u);
  std::set<uint32_t> seen;
  for (uint32_t i : result.inliers) {
    EXPECT_EQ(i % 2, 0u) << "the wrong candidate of keypoint " << keypoints[i] << " was kept";
    EXPECT_TRUE(seen.insert(keypoints[i]).second);
  }
  EXPECT_DOUBLE_EQ(result.inlier_ratio, 1.0);
}

TEST(AbsolutePoseRansacTest, ThresholdIsTwoPixelsAsAnAngle) {
  AbsolutePoseRansacOptions options;
  options.pixel_sigma = 2.0;
  options.focal_length_px = 460.0;
  EXPECT_NEAR(options.ThresholdAngleCost(), 1.0 - std::cos(std::atan(2.0 / 460.0)), 1e-15);
  EXPECT_NEAR(options.ThresholdAngleCost(), 9.45e-6, 1e-7);
}

}  // namespace
}  // namespace longmap::loc
