#include "shared/features/brisk_describer.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "shared/features/grid_detector.h"
#include "tests/unit/features/textured_scene.h"

namespace longmap::features {
namespace {

class BriskDescriberTest : public ::testing::Test {
 protected:
  // One describer for all: cv::BRISK builds its rotated-pattern tables on creation (slow).
  static const BriskDescriber& Describer() {
    static const BriskDescriber describer;
    return describer;
  }
  cv::Mat image_ = testing::MakeTexture(320, 240, /*seed=*/3);
  std::vector<cv::KeyPoint> keypoints_ = [this] {
    GridDetectorOptions options;
    options.max_features = 150;
    options.border_px = 40;  // far enough inside for every test below
    return GridDetector(options).Detect(image_, {}).value();
  }();
};

TEST_F(BriskDescriberTest, KeepsEveryInputIndexAndFlagsBorderPoints) {
  // Interleave points BRISK cannot describe (on the border) with good ones.
  std::vector<cv::Point2f> points;
  for (int i = 0; i < 10; ++i) {
    points.push_back(keypoints_[i].pt);
    points.emplace_back(1.0f + i, 120.0f);  // 1..10 px from the left edge
  }
  const auto d = Describer().Describe(image_, points);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  ASSERT_EQ(d->descriptors.rows, 20);
  EXPECT_EQ(d->descriptors.cols, kBriskDescriptorBytes);
  EXPECT_EQ(d->num_valid, 10);
  for (int i = 0; i < 20; ++i) {
    const bool interior = i % 2 == 0;
    EXPECT_EQ(d->valid[i], interior ? 1 : 0) << i;
    const int non_zero = cv::countNonZero(d->descriptors.row(i));
    if (interior) {
      EXPECT_GT(non_zero, 0) << i;
      EXPECT_GE(d->angle_deg[i], 0.0f);
      EXPECT_LT(d->angle_deg[i], 360.0f);
      EXPECT_EQ(d->size_px[i], 7.0f);
    } else {
      EXPECT_EQ(non_zero, 0) << i;
      EXPECT_EQ(d->angle_deg[i], -1.0f);
    }
  }
  // The same interior points alone give the same descriptors.
  std::vector<cv::Point2f> interior_only;
  for (int i = 0; i < 10; ++i) interior_only.push_back(keypoints_[i].pt);
  const auto alone = Describer().Describe(image_, interior_only);
  ASSERT_TRUE(alone.ok());
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(BriskDescriber::Distance(alone->descriptors.ptr(i), d->descriptors.ptr(2 * i)), 0);
  }
}

TEST_F(BriskDescriberTest, DetectorBorderIsExactlyWhatBriskNeedsAtTheFinestScale) {
  // Every corner the detector can return (x in [border, width - border)) has a descriptor, and
  // one pixel further out has none: the default border_px is BRISK's own.
  const float b = static_cast<float>(GridDetectorOptions().border_px);
  const float w = static_cast<float>(image_.cols), h = static_cast<float>(image_.rows);
  const std::vector<cv::Point2f> points = {
      {b, 120.0f}, {b - 1.0f, 120.0f}, {w - b - 1.0f, 120.0f}, {w - b, 120.0f},
      {160.0f, b}, {160.0f, b - 1.0f}, {160.0f, h - b - 1.0f}, {160.0f, h - b}};
  const auto d = Describer().Describe(image_, points);
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d->valid, (std::vector<uint8_t>{1, 0, 1, 0, 1, 0, 1, 0}));
}

TEST_F(BriskDescriberTest, ShiftedImageGivesTheSameDescriptors) {
  // An integer translation moves the pattern by whole pixels; only float rounding of the
  // pattern's sample positions differs (a few bits of 512, hundredths of a degree).
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 7, 0, 1, -5);
  cv::Mat shifted;
  cv::warpAffine(image_, shifted, shift, image_.size(), cv::INTER_NEAREST);
  std::vector<cv::Point2f> a, b;
  for (const cv::KeyPoint& k : keypoints_) {
    a.push_back(k.pt);
    b.emplace_back(k.pt.x + 7.0f, k.pt.y - 5.0f);
  }
  const auto da = Describer().Describe(image_, a);
  const auto db = Describer().Describe(shifted, b);
  ASSERT_TRUE(da.ok() && db.ok());
  int compared = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!da->valid[i] || !db->valid[i] || b[i].x > 280.0f || b[i].y < 40.0f) continue;
    EXPECT_LE(BriskDescriber::Distance(da->descriptors.ptr(i), db->descriptors.ptr(i)), 8);
    EXPECT_NEAR(da->angle_deg[i], db->angle_deg[i], 0.01);
    ++compared;
  }
  EXPECT_GT(compared, 50);
}

TEST_F(BriskDescriberTest, RotatedImageMatchesByNearestNeighbourAndOrientation) {
  // Rotate by 30 deg about the image centre; true positions follow the same affine map.
  const double angle_deg = 30.0;
  const cv::Point2f centre(159.5f, 119.5f);
  const cv::Mat A = cv::getRotationMatrix2D(centre, angle_deg, 1.0);
  cv::Mat rotated;
  cv::warpAffine(image_, rotated, A, image_.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT_101);
  std::vector<cv::Point2f> a, b;
  for (const cv::KeyPoint& k : keypoints_) {
    const cv::Point2f p(static_cast<float>(A.at<double>(0, 0) * k.pt.x +
                                           A.at<double>(0, 1) * k.pt.y + A.at<double>(0, 2)),
                        static_cast<float>(A.at<double>(1, 0) * k.pt.x +
                                           A.at<double>(1, 1) * k.pt.y + A.at<double>(1, 2)));
    if (p.x < 40 || p.y < 40 || p.x > 280 || p.y > 200) continue;
    a.push_back(k.pt);
    b.push_back(p);
  }
  ASSERT_GT(a.size(), 40u);
  const auto da = Describer().Describe(image_, a);
  const auto db = Describer().Describe(rotated, b);
  ASSERT_TRUE(da.ok() && db.ok());
  int correct = 0, orientation_ok = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    int best = -1, best_distance = 1 << 30;
    for (size_t j = 0; j < b.size(); ++j) {
      const int distance = BriskDescriber::Distance(da->descriptors.ptr(i), db->descriptors.ptr(j));
      if (distance < best_distance) best_distance = distance, best = static_cast<int>(j);
    }
    correct += best == static_cast<int>(i);
    // OpenCV's image rotation is counter-clockwise on screen; keypoint angles are clockwise
    // (y down), so the orientation decreases by 30 deg.
    double delta = std::fmod(da->angle_deg[i] - db->angle_deg[i] + 720.0, 360.0);
    if (delta > 180.0) delta -= 360.0;
    orientation_ok += std::abs(delta - angle_deg) < 10.0;
  }
  EXPECT_GE(correct, static_cast<int>(0.9 * a.size()));
  EXPECT_GE(orientation_ok, static_cast<int>(0.8 * a.size()));
}

TEST(BriskDistanceTest, CountsDifferingBits) {
  uint8_t a[kBriskDescriptorBytes] = {};
  uint8_t b[kBriskDescriptorBytes] = {};
  EXPECT_EQ(BriskDescriber::Distance(a, b), 0);
  b[0] = 0xff;   // 8 bits
  b[13] = 0x05;  // 2 bits
  b[63] = 0x80;  // 1 bit
  EXPECT_EQ(BriskDescriber::Distance(a, b), 11);
  std::fill(a, a + kBriskDescriptorBytes, 0xff);
  EXPECT_EQ(BriskDescriber::Distance(a, b), 512 - 11);
}

TEST(BriskDescriberInputTest, RejectsBadImagesAndOptions) {
  const auto d = BriskDescriber().Describe(cv::Mat(), std::vector<cv::Point2f>{{1.0f, 1.0f}});
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().message(),
            "BriskDescriber::Describe: expected a non-empty 8-bit grey image");
  BriskDescriberOptions options;
  options.pattern_scale = 0.0f;
  EXPECT_EQ(options.Validate().message(),
            "BriskDescriberOptions.pattern_scale: expected in (0.1, 10], got 0");
}

}  // namespace
}  // namespace longmap::features
