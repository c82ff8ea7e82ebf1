#include "shared/features/klt_tracker.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "shared/core/so3.h"
#include "shared/features/feature_prediction.h"
#include "shared/features/grid_detector.h"
#include "tests/unit/features/textured_scene.h"

namespace longmap::features {
namespace {

using testing::PinholeCamera;

// A 376x240 pinhole camera (f = 300 px) over a textured plane 2 m away; texels ~ pixels.
class KltTrackerTest : public ::testing::Test {
 protected:
  KltTrackerTest() {
    plane_.texture = testing::MakeTexture(1024, 1024, /*seed=*/11);
    plane_.depth_m = 2.0;
    plane_.texels_per_m = 150.0;
  }

  std::vector<cv::Point2f> Corners(const cv::Mat& image, int max_features) const {
    GridDetectorOptions options;
    options.max_features = max_features;
    const std::vector<cv::KeyPoint> keypoints = GridDetector(options).Detect(image, {}).value();
    std::vector<cv::Point2f> points;
    for (const cv::KeyPoint& k : keypoints) {
      points.push_back(k.pt);
    }
    return points;
  }

  ImagePyramid Pyramid(const cv::Mat& image) const {
    return ImagePyramid::Build(image, PyramidOptionsFor(KltOptions())).value();
  }

  // Pixel error of each tracked point against the true correspondence (-1: untracked, or the
  // truth leaves the image).
  std::vector<double> Errors(const std::vector<cv::Point2f>& from, const KltResult& result,
                             const core::SE3& T_W_C0, const core::SE3& T_W_C1) const {
    std::vector<double> errors(from.size(), -1.0);
    for (size_t i = 0; i < from.size(); ++i) {
      Eigen::Vector2d truth;
      if (!result.tracked(i) ||
          !testing::TransferPixel(plane_, camera_, T_W_C0, Eigen::Vector2d(from[i].x, from[i].y),
                                  camera_, T_W_C1, &truth)) {
        continue;
      }
      errors[i] = (truth - Eigen::Vector2d(result.points[i].x, result.points[i].y)).norm();
    }
    return errors;
  }

  sensors::Camera camera_ = PinholeCamera(376, 240, 300.0);
  testing::TexturedPlane plane_;
};

TEST_F(KltTrackerTest, GeneralMotionIsTrackedToSubPixelAccuracy) {
  // Translation (6.5 cm: 8-10 px of flow) and a 1.5 deg rotation: a homography with perspective.
  const core::SE3 T_W_C0 = core::SE3::Identity();
  const core::SE3 T_W_C1(core::ExpSO3(Eigen::Vector3d(0.01, -0.02, 0.015)),
                         Eigen::Vector3d(0.05, 0.03, 0.03));
  const cv::Mat image0 = testing::RenderPlane(plane_, camera_, T_W_C0);
  const cv::Mat image1 = testing::RenderPlane(plane_, camera_, T_W_C1);
  const std::vector<cv::Point2f> points = Corners(image0, 200);
  ASSERT_GE(points.size(), 180u);

  const auto result = TrackKlt(Pyramid(image0), Pyramid(image1), points, nullptr, KltOptions());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_GE(result->num_tracked, static_cast<int>(0.95 * points.size()));
  std::vector<double> errors = Errors(points, *result, T_W_C0, T_W_C1);
  errors.erase(std::remove(errors.begin(), errors.end(), -1.0), errors.end());
  ASSERT_GE(errors.size(), static_cast<size_t>(0.95 * points.size()));
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.1);  // median
  EXPECT_LT(errors.back(), 0.3);              // every tracked point: sub-pixel
}

TEST_F(KltTrackerTest, RotationPredictionTracksWhatASinglePyramidLevelCannotReach) {
  // A 5 deg pan (~26 px of flow) with no pyramid and a small window: KLT alone converges only
  // near its start; seeded at Project(R * f0), it starts at the answer (pure rotation is exact).
  const core::SE3 T_W_C0 = core::SE3::Identity();
  const Eigen::Matrix3d R_W_C1 =
      core::ExpSO3(Eigen::Vector3d(0.0, 5.0 * std::numbers::pi / 180.0, 0.0)).toRotationMatrix();
  const core::SE3 T_W_C1(R_W_C1, Eigen::Vector3d::Zero());
  const cv::Mat image0 = testing::RenderPlane(plane_, camera_, T_W_C0);
  const cv::Mat image1 = testing::RenderPlane(plane_, camera_, T_W_C1);
  const std::vector<cv::Point2f> points = Corners(image0, 200);

  std::vector<Eigen::Vector3d> bearings;
  std::vector<uint8_t> ok;
  UnprojectPoints(camera_, points, &bearings, &ok);
  std::vector<cv::Point2f> predicted;
  const Eigen::Matrix3d R_C1_C0 = R_W_C1.transpose();
  PredictWithRotation(camera_, R_C1_C0, points, bearings, &predicted);

  KltOptions options;
  options.max_level = 0;
  options.window_size_px = 9;
  const ImagePyramid p0 = Pyramid(image0), p1 = Pyramid(image1);
  const auto seeded = TrackKlt(p0, p1, points, &predicted, options);
  const auto unseeded = TrackKlt(p0, p1, points, nullptr, options);
  ASSERT_TRUE(seeded.ok() && unseeded.ok());

  int seeded_good = 0, unseeded_good = 0, visible = 0;
  const std::vector<double> e_seeded = Errors(points, *seeded, T_W_C0, T_W_C1);
  const std::vector<double> e_unseeded = Errors(points, *unseeded, T_W_C0, T_W_C1);
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d truth;
    if (!testing::TransferPixel(plane_, camera_, T_W_C0, Eigen::Vector2d(points[i].x, points[i].y),
                                camera_, T_W_C1, &truth) ||
        !camera_.IsInImage(truth, 8.0)) {
      continue;
    }
    ++visible;
    // The prediction itself is the truth (pure rotation).
    EXPECT_NEAR(predicted[i].x, truth.x(), 1e-3);
    EXPECT_NEAR(predicted[i].y, truth.y(), 1e-3);
    // Sub-pixel, not better: a 5 deg pan shears the patches near the edges, which the
    // translation-only KLT model absorbs as ~0.2 px of bias.
    seeded_good += e_seeded[i] >= 0.0 && e_seeded[i] < 0.5;
    unseeded_good += e_unseeded[i] >= 0.0 && e_unseeded[i] < 0.5;
  }
  ASSERT_GT(visible, 120);
  EXPECT_GE(seeded_good, static_cast<int>(0.95 * visible));
  EXPECT_LT(unseeded_good, static_cast<int>(0.2 * visible));
}

TEST_F(KltTrackerTest, ForwardBackwardCheckRejectsOccludedPoints) {
  // The same view, but a patch of different texture covers the left half of image 1: points
  // there have no true match. What KLT reports as tracked must be right.
  const cv::Mat image0 = testing::RenderPlane(plane_, camera_, core::SE3::Identity());
  cv::Mat image1 = image0.clone();
  const cv::Mat other = testing::MakeTexture(376, 240, /*seed=*/99);
  other(cv::Rect(0, 0, 150, 240)).copyTo(image1(cv::Rect(0, 0, 150, 240)));
  const std::vector<cv::Point2f> points = Corners(image0, 300);

  const auto result = TrackKlt(Pyramid(image0), Pyramid(image1), points, nullptr, KltOptions());
  ASSERT_TRUE(result.ok());
  int occluded = 0, rejected_occluded = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const bool inside = points[i].x < 150.0f - 10.0f;  // window fully in the new texture
    const bool outside = points[i].x > 150.0f + 10.0f;
    if (inside) {
      ++occluded;
      rejected_occluded += !result->tracked(i);
    }
    if (outside) {
      EXPECT_TRUE(result->tracked(i)) << i;
      EXPECT_LT(cv::norm(result->points[i] - points[i]), 0.05) << i;
    }
  }
  ASSERT_GT(occluded, 60);
  EXPECT_GT(result->num_forward_backward, 0);
  EXPECT_GE(rejected_occluded, static_cast<int>(0.9 * occluded));
}

TEST_F(KltTrackerTest, RejectsMismatchedInputs) {
  const cv::Mat image = testing::RenderPlane(plane_, camera_, core::SE3::Identity());
  const ImagePyramid p = Pyramid(image);
  const ImagePyramid small = ImagePyramid::Build(image(cv::Rect(0, 0, 100, 100)).clone()).value();
  const std::vector<cv::Point2f> points = {{50.0f, 50.0f}, {60.0f, 60.0f}};
  const auto mismatch = TrackKlt(p, small, points, nullptr, KltOptions());
  ASSERT_FALSE(mismatch.ok());
  EXPECT_EQ(mismatch.status().message(),
            "TrackKlt: expected two non-empty pyramids of the same size, got 376x240 and 100x100");
  const std::vector<cv::Point2f> one_guess = {{50.0f, 50.0f}};
  EXPECT_EQ(TrackKlt(p, p, points, &one_guess, KltOptions()).status().message(),
            "TrackKlt: 1 initial guesses for 2 points");
  KltOptions wide;
  wide.window_size_px = 31;
  EXPECT_EQ(TrackKlt(p, p, points, nullptr, wide).status().message(),
            "TrackKlt: KltOptions.window_size_px 31 is larger than the window the pyramids were "
            "built for");
  KltOptions even;
  even.window_size_px = 20;
  EXPECT_EQ(even.Validate().message(),
            "KltOptions.window_size_px: expected odd in [3, 101] px, got 20");
}

}  // namespace
}  // namespace longmap::features
