#include "shared/features/stereo_matcher.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "shared/core/so3.h"
#include "shared/features/feature_prediction.h"
#include "shared/features/grid_detector.h"
#include "tests/unit/features/textured_scene.h"

namespace longmap::features {
namespace {

constexpr double kBaselineM = 0.11;  // EuRoC's
constexpr double kFocalPx = 300.0;

// A fronto-parallel textured plane 2 m in front of the left camera (C0 = W); the right camera
// sits kBaselineM to the right: T_C1_C0 = (I, (-b, 0, 0)).
class StereoMatcherTest : public ::testing::Test {
 protected:
  StereoMatcherTest() {
    plane_.texture = testing::MakeTexture(1024, 1024, /*seed=*/21);
    plane_.depth_m = 2.0;
    plane_.texels_per_m = 150.0;
  }

  struct Left {
    ImagePyramid pyramid;
    std::vector<cv::Point2f> points;
    std::vector<Eigen::Vector3d> bearings;
  };
  Left MakeLeft(const sensors::Camera& camera) const {
    Left left;
    const cv::Mat image = testing::RenderPlane(plane_, camera, core::SE3::Identity());
    left.pyramid = ImagePyramid::Build(image).value();
    GridDetectorOptions options;
    options.max_features = 200;
    const std::vector<cv::KeyPoint> corners = GridDetector(options).Detect(image, {}).value();
    for (const cv::KeyPoint& k : corners) left.points.push_back(k.pt);
    std::vector<uint8_t> ok;
    UnprojectPoints(camera, left.points, &left.bearings, &ok);
    return left;
  }
  ImagePyramid RenderRight(const sensors::Camera& camera, const core::SE3& T_C1_C0) const {
    return ImagePyramid::Build(testing::RenderPlane(plane_, camera, T_C1_C0.Inverse())).value();
  }

  testing::TexturedPlane plane_;
  sensors::Camera pinhole_ = testing::PinholeCamera(376, 240, kFocalPx);
  core::SE3 T_C1_C0_{Eigen::Quaterniond::Identity(), Eigen::Vector3d(-kBaselineM, 0.0, 0.0)};
};

TEST_F(StereoMatcherTest, FrontoParallelPlaneGivesTheExactDisparity) {
  const Left left = MakeLeft(pinhole_);
  const auto matcher = StereoMatcher::Create(pinhole_, pinhole_, T_C1_C0_, StereoMatcherOptions());
  ASSERT_TRUE(matcher.ok()) << matcher.status().ToString();
  const auto matches =
      matcher->Match(left.pyramid, RenderRight(pinhole_, T_C1_C0_), left.points, left.bearings);
  ASSERT_TRUE(matches.ok()) << matches.status().ToString();
  // d = f b / z = 300 * 0.11 / 2 = 16.5 px, and rectified: no vertical offset. Features within
  // 17 px of the left border have no match (they leave the right image).
  const double disparity_px = kFocalPx * kBaselineM / plane_.depth_m;
  int visible = 0;
  std::vector<double> errors;
  for (size_t i = 0; i < left.points.size(); ++i) {
    visible += left.points[i].x > disparity_px + 4.0;
    if (!matches->matched(i)) continue;
    const cv::Point2f& r = matches->points_right[i];
    errors.push_back(std::hypot(left.points[i].x - r.x - disparity_px, left.points[i].y - r.y));
    EXPECT_NEAR(matches->bearings_right[i].norm(), 1.0, 1e-9);
  }
  EXPECT_GE(matches->num_matched, static_cast<int>(0.95 * visible));
  std::sort(errors.begin(), errors.end());
  ASSERT_FALSE(errors.empty());
  EXPECT_LT(errors[errors.size() / 2], 0.05);
  EXPECT_LT(errors.back(), 0.2);
  EXPECT_EQ(matches->num_epipolar_rejected, 0);
}

TEST_F(StereoMatcherTest, FisheyePairWithRotatedExtrinsicsMatchesTheTruth) {
  const sensors::Camera fisheye = testing::FisheyeCamera(376, 240, 170.0);
  const core::SE3 T_C1_C0(core::ExpSO3(Eigen::Vector3d(0.01, -0.04, 0.02)),
                          Eigen::Vector3d(-0.1, 0.005, 0.002));
  const Left left = MakeLeft(fisheye);
  const auto matcher = StereoMatcher::Create(fisheye, fisheye, T_C1_C0, StereoMatcherOptions());
  ASSERT_TRUE(matcher.ok());
  const auto matches =
      matcher->Match(left.pyramid, RenderRight(fisheye, T_C1_C0), left.points, left.bearings);
  ASSERT_TRUE(matches.ok());
  int visible = 0;
  std::vector<double> errors;
  for (size_t i = 0; i < left.points.size(); ++i) {
    Eigen::Vector2d truth;
    if (!testing::TransferPixel(plane_, fisheye, core::SE3::Identity(),
                                Eigen::Vector2d(left.points[i].x, left.points[i].y), fisheye,
                                T_C1_C0.Inverse(), &truth) ||
        !fisheye.IsInImage(truth, 12.0)) {
      continue;
    }
    ++visible;
    if (!matches->matched(i)) continue;
    errors.push_back(
        (truth - Eigen::Vector2d(matches->points_right[i].x, matches->points_right[i].y)).norm());
  }
  ASSERT_GT(visible, 120);
  EXPECT_GE(errors.size(), static_cast<size_t>(0.9 * visible));
  std::sort(errors.begin(), errors.end());
  // The lens bends the patches, which translation-only KLT absorbs as a little bias.
  EXPECT_LT(errors[errors.size() / 2], 0.1);
  EXPECT_LT(errors.back(), 0.5);
}

TEST_F(StereoMatcherTest, MatchesOffTheEpipolarPlaneAreRejected) {
  // The right camera is really 4 px (2.7 cm at 2 m) lower than calibrated: KLT finds every
  // match, 4 px off the epipolar lines of the calibration.
  const core::SE3 T_C1_C0_true(Eigen::Quaterniond::Identity(),
                               Eigen::Vector3d(-kBaselineM, 4.0 * plane_.depth_m / kFocalPx, 0.0));
  const Left left = MakeLeft(pinhole_);
  const ImagePyramid right = RenderRight(pinhole_, T_C1_C0_true);
  const auto strict = StereoMatcher::Create(pinhole_, pinhole_, T_C1_C0_, StereoMatcherOptions());
  const auto matches = strict->Match(left.pyramid, right, left.points, left.bearings);
  ASSERT_TRUE(matches.ok());
  EXPECT_EQ(matches->num_matched, 0);
  EXPECT_GT(matches->num_epipolar_rejected, static_cast<int>(0.9 * left.points.size()));
  // With a 5 px tolerance the same matches pass: the rejection was the epipolar check's.
  StereoMatcherOptions loose;
  loose.max_epipolar_error_px = 5.0;
  const auto passed = StereoMatcher::Create(pinhole_, pinhole_, T_C1_C0_, loose)
                          ->Match(left.pyramid, right, left.points, left.bearings);
  EXPECT_GT(passed->num_matched, static_cast<int>(0.8 * left.points.size()));
}

TEST_F(StereoMatcherTest, NegativeDisparityIsRejectedAsBehindTheCameras) {
  // Right image taken from the left of C0: every match lies on its epipolar line, beyond the
  // point at infinity (the rays diverge).
  const core::SE3 T_C1_C0_mirrored(Eigen::Quaterniond::Identity(),
                                   Eigen::Vector3d(kBaselineM, 0.0, 0.0));
  const Left left = MakeLeft(pinhole_);
  const auto matches = StereoMatcher::Create(pinhole_, pinhole_, T_C1_C0_, StereoMatcherOptions())
                           ->Match(left.pyramid, RenderRight(pinhole_, T_C1_C0_mirrored),
                                   left.points, left.bearings);
  ASSERT_TRUE(matches.ok());
  EXPECT_EQ(matches->num_matched, 0);
  EXPECT_GT(matches->num_behind_rejected, static_cast<int>(0.7 * left.points.size()));
}

TEST_F(StereoMatcherTest, FarDepthPriorStillConverges) {
  StereoMatcherOptions options;
  options.depth_prior_m = 100.0;  // seeds at ~0.3 px disparity; the truth is 16.5 px
  const Left left = MakeLeft(pinhole_);
  const auto matches =
      StereoMatcher::Create(pinhole_, pinhole_, T_C1_C0_, options)
          ->Match(left.pyramid, RenderRight(pinhole_, T_C1_C0_), left.points, left.bearings);
  ASSERT_TRUE(matches.ok());
  EXPECT_GT(matches->num_matched, static_cast<int>(0.85 * left.points.size()));
}

// Disparity errors (px) of the matched features against the plane's d = f b / z, and the number
// of left features whose match is inside the right image.
std::vector<double> DisparityErrors(const std::vector<cv::Point2f>& left, const StereoMatches& m,
                                    double disparity_px, int* visible) {
  std::vector<double> errors;
  *visible = 0;
  for (size_t i = 0; i < left.size(); ++i) {
    *visible += left[i].x > disparity_px + 4.0;
    if (!m.matched(i)) continue;
    const cv::Point2f& r = m.points_right[i];
    errors.push_back(std::hypot(left[i].x - r.x - disparity_px, left[i].y - r.y));
  }
  std::sort(errors.begin(), errors.end());
  return errors;
}

TEST_F(StereoMatcherTest, SeededFeaturesMatchOnTheShallowPyramid) {
  // The depth prior alone cannot reach the truth here: it seeds at 0.3 px disparity and may
  // search level 0 only (+-5 px), the truth is 16.5 px. The seeds (a previous frame's disparity,
  // 1.5 px and 0.8 px off) are what finds it, on seeded_klt's levels 0-1.
  StereoMatcherOptions options;
  options.depth_prior_m = 100.0;
  options.klt.max_level = 0;
  const double disparity_px = kFocalPx * kBaselineM / plane_.depth_m;
  const Left left = MakeLeft(pinhole_);
  std::vector<cv::Point2f> seeds;
  for (const cv::Point2f& p : left.points) {
    seeds.emplace_back(p.x - static_cast<float>(disparity_px + 1.5), p.y + 0.8f);
  }
  const auto matcher = StereoMatcher::Create(pinhole_, pinhole_, T_C1_C0_, options);
  const auto matches = matcher->Match(left.pyramid, RenderRight(pinhole_, T_C1_C0_), left.points,
                                      left.bearings, &seeds);
  ASSERT_TRUE(matches.ok()) << matches.status().ToString();
  int visible = 0;
  const std::vector<double> errors = DisparityErrors(left.points, *matches, disparity_px, &visible);
  EXPECT_EQ(matches->num_seeded, static_cast<int>(left.points.size()));
  EXPECT_GE(matches->num_matched, static_cast<int>(0.95 * visible));
  // Only the features whose match leaves the right image fail the seeded search.
  EXPECT_LE(matches->num_seed_fallbacks,
            static_cast<int>(left.points.size()) - matches->num_matched);
  ASSERT_FALSE(errors.empty());
  EXPECT_LT(errors[errors.size() / 2], 0.05);
  EXPECT_LT(errors.back(), 0.2);

  // Without the seeds the same matcher finds few of the true matches (KLT on level 0 reaches a
  // few px; some converge on a wrong spot along the epipolar line): the seeds did the work.
  const auto unseeded = matcher->Match(left.pyramid, RenderRight(pinhole_, T_C1_C0_),
                                       left.points, left.bearings);
  int unseeded_visible = 0;
  const std::vector<double> unseeded_errors =
      DisparityErrors(left.points, *unseeded, disparity_px, &unseeded_visible);
  const auto correct = std::count_if(unseeded_errors.begin(), unseeded_errors.end(),
                                     [](double e) { return e < 0.2; });
  EXPECT_LT(correct, static_cast<long>(0.25 * visible));
}

TEST_F(StereoMatcherTest, WrongSeedsFallBackToTheDepthPrior) {
  // Seeds 25 px off the epipolar line, beyond the seeded search's +-9 px: each seeded search
  // fails a check, and the full search from the depth prior finds every match anyway.
  const double disparity_px = kFocalPx * kBaselineM / plane_.depth_m;
  const Left left = MakeLeft(pinhole_);
  std::vector<cv::Point2f> seeds;
  for (const cv::Point2f& p : left.points) {
    seeds.emplace_back(p.x - static_cast<float>(disparity_px), p.y + 25.0f);
  }
  const auto matches = StereoMatcher::Create(pinhole_, pinhole_, T_C1_C0_, StereoMatcherOptions())
                           ->Match(left.pyramid, RenderRight(pinhole_, T_C1_C0_), left.points,
                                   left.bearings, &seeds);
  ASSERT_TRUE(matches.ok()) << matches.status().ToString();
  int visible = 0;
  const std::vector<double> errors = DisparityErrors(left.points, *matches, disparity_px, &visible);
  EXPECT_GE(matches->num_seed_fallbacks, static_cast<int>(0.9 * visible));
  EXPECT_GE(matches->num_matched, static_cast<int>(0.95 * visible));
  ASSERT_FALSE(errors.empty());
  EXPECT_LT(errors[errors.size() / 2], 0.05);
  EXPECT_LT(errors.back(), 0.2);
}

TEST_F(StereoMatcherTest, RejectsBadCalibrationAndInputs) {
  const auto no_baseline =
      StereoMatcher::Create(pinhole_, pinhole_, core::SE3::Identity(), StereoMatcherOptions());
  ASSERT_FALSE(no_baseline.ok());
  EXPECT_EQ(no_baseline.status().message(),
            "StereoMatcher: baseline |t_C1_C0| = 0 m, expected >= 0.001 m");

  sensors::Rig rig;
  rig.cameras.push_back({"cam0", pinhole_, core::SE3::Identity(), 20.0});
  rig.cameras.push_back({"cam1", pinhole_, T_C1_C0_.Inverse(), 20.0});
  const auto from_rig = StereoMatcher::FromRig(rig, 0, 1, StereoMatcherOptions());
  ASSERT_TRUE(from_rig.ok());
  EXPECT_LT((from_rig->T_C1_C0().t() - T_C1_C0_.t()).norm(), 1e-12);
  EXPECT_EQ(StereoMatcher::FromRig(rig, 0, 2, StereoMatcherOptions()).status().message(),
            "StereoMatcher::FromRig: camera indices 0, 2 for a rig of 2 cameras");

  const Left left = MakeLeft(pinhole_);
  const ImagePyramid small = ImagePyramid::Build(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0))).value();
  EXPECT_EQ(from_rig->Match(left.pyramid, small, left.points, left.bearings).status().message(),
            "StereoMatcher::Match: right image is 100x100, its camera 376x240");
  const std::vector<cv::Point2f> one_seed(1);
  EXPECT_EQ(from_rig
                ->Match(left.pyramid, left.pyramid, left.points, left.bearings, &one_seed)
                .status()
                .message(),
            "StereoMatcher::Match: 1 seeds for " + std::to_string(left.points.size()) + " points");
  StereoMatcherOptions options;
  options.depth_prior_m = 0.0;
  EXPECT_EQ(options.Validate().message(),
            "StereoMatcherOptions.depth_prior_m: expected a positive depth in m, got 0");
}

}  // namespace
}  // namespace longmap::features
