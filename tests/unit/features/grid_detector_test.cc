#include "shared/features/grid_detector.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "tests/unit/features/textured_scene.h"

namespace longmap::features {
namespace {

double MinPairwiseDistance(const std::vector<cv::Point2f>& points) {
  double best = 1e9;
  for (size_t i = 0; i < points.size(); ++i) {
    for (size_t j = i + 1; j < points.size(); ++j) {
      best = std::min(best, static_cast<double>(cv::norm(points[i] - points[j])));
    }
  }
  return best;
}

std::vector<cv::Point2f> Points(const std::vector<cv::KeyPoint>& keypoints) {
  std::vector<cv::Point2f> points;
  for (const cv::KeyPoint& k : keypoints) points.push_back(k.pt);
  return points;
}

class GridDetectorTest : public ::testing::Test {
 protected:
  // 752x480, the size the VIO runs at: rich enough for the full 700-feature budget.
  cv::Mat image_ = testing::MakeTexture(752, 480, /*seed=*/7);
};

TEST_F(GridDetectorTest, FillsTheBudgetExactlyPerCellWithNmsAndBorder) {
  const GridDetectorOptions options;  // 700 features, 4x2 cells, 8 px, border 13 px
  const GridDetector detector(options);
  DetectionStats stats;
  const auto keypoints = detector.Detect(image_, {}, &stats);
  ASSERT_TRUE(keypoints.ok()) << keypoints.status().ToString();
  ASSERT_EQ(keypoints->size(), 700u);
  EXPECT_EQ(stats.num_new, 700);
  EXPECT_GT(stats.num_candidates, 700);

  // 700 / 8 = 87.5: cells 0-3 (the top row) hold 88, cells 4-7 hold 87.
  std::vector<int> per_cell(8, 0);
  for (const cv::KeyPoint& k : *keypoints) {
    ++per_cell[detector.CellOf(k.pt, image_.cols, image_.rows)];
    EXPECT_GE(k.pt.x, 13.0f);
    EXPECT_GE(k.pt.y, 13.0f);
    EXPECT_LT(k.pt.x, 752.0f - 13.0f);
    EXPECT_LT(k.pt.y, 480.0f - 13.0f);
    EXPECT_EQ(k.size, 7.0f);
    EXPECT_GT(k.response, 0.0f);
  }
  EXPECT_EQ(per_cell, (std::vector<int>{88, 88, 88, 88, 87, 87, 87, 87}));
  EXPECT_GE(MinPairwiseDistance(Points(*keypoints)), 8.0);
  // The cell index follows the grid: x in [188, 376) and y in [240, 480) is cell 5.
  EXPECT_EQ(detector.CellOf(cv::Point2f(200.0f, 300.0f), 752, 480), 5);
}

TEST_F(GridDetectorTest, ExistingTracksCountAgainstTheirCellAndSuppressNewCorners) {
  const GridDetector detector(GridDetectorOptions{});
  // 40 tracks in cell 0 (x < 188, y < 240) on a 20 px lattice.
  std::vector<cv::Point2f> existing;
  for (int i = 0; i < 40; ++i)
    existing.emplace_back(20.0f + 20.0f * (i % 8), 20.0f + 20.0f * (i / 8));
  const auto keypoints = detector.Detect(image_, existing);
  ASSERT_TRUE(keypoints.ok());
  ASSERT_EQ(keypoints->size(), 700u - 40u);
  int in_cell0 = 0;
  for (const cv::KeyPoint& k : *keypoints) {
    in_cell0 += detector.CellOf(k.pt, image_.cols, image_.rows) == 0;
    for (const cv::Point2f& e : existing) EXPECT_GE(cv::norm(k.pt - e), 8.0);
  }
  EXPECT_EQ(in_cell0, 88 - 40);
}

TEST_F(GridDetectorTest, SpendsTheBudgetOnTheEmptiestCellsFirst) {
  GridDetectorOptions options;
  options.max_features = 80;  // capacity 10 per cell
  options.nms_radius_px = 4.0;
  const GridDetector detector(options);
  // Cell 0 is over capacity with 30 tracks: 50 new ones for the 7 empty cells, 70 places.
  std::vector<cv::Point2f> existing;
  for (int i = 0; i < 30; ++i)
    existing.emplace_back(15.0f + 15.0f * (i % 10), 20.0f + 20.0f * (i / 10));
  const auto keypoints = detector.Detect(image_, existing);
  ASSERT_TRUE(keypoints.ok());
  ASSERT_EQ(keypoints->size(), 50u);
  std::vector<int> per_cell(8, 0);
  for (const cv::KeyPoint& k : *keypoints) ++per_cell[detector.CellOf(k.pt, 752, 480)];
  EXPECT_EQ(per_cell[0], 0);
  // Round-robin over the emptiest cells: 50 = 7 * 7 + 1.
  EXPECT_EQ(*std::max_element(per_cell.begin() + 1, per_cell.end()), 8);
  EXPECT_EQ(*std::min_element(per_cell.begin() + 1, per_cell.end()), 7);
  // Nothing when the tracks already fill the budget.
  existing.resize(80, cv::Point2f(400.0f, 300.0f));
  EXPECT_TRUE(detector.Detect(image_, existing)->empty());
}

TEST_F(GridDetectorTest, LowContrastCellIsSearchedAgainAtTheLowThreshold) {
  // Cell 7 (bottom right) at 1/4 of the contrast: few corners pass FAST at 20 there.
  cv::Mat image = image_.clone();
  cv::Mat cell = image(cv::Rect(564, 240, 188, 240));
  cell.convertTo(cell, CV_8U, 1.0 / 4.0, 100.0);
  GridDetectorOptions with_retry;
  GridDetectorOptions without_retry;
  without_retry.min_fast_threshold = without_retry.fast_threshold;
  DetectionStats stats;
  const auto retried = GridDetector(with_retry).Detect(image, {}, &stats);
  const auto single = GridDetector(without_retry).Detect(image, {});
  ASSERT_TRUE(retried.ok() && single.ok());
  const auto count_cell7 = [](const std::vector<cv::KeyPoint>& ks) {
    return std::count_if(ks.begin(), ks.end(), [](const cv::KeyPoint& k) {
      return k.pt.x >= 564.0f && k.pt.y >= 240.0f;
    });
  };
  EXPECT_EQ(stats.num_retried_cells, 1);
  EXPECT_LT(count_cell7(*single), 87);  // cannot fill the cell on its own
  EXPECT_EQ(count_cell7(*retried), 87);
}

TEST_F(GridDetectorTest, NmsRadiusIsHonouredForOtherRadii) {
  for (const double radius : {3.0, 15.0}) {
    GridDetectorOptions options;
    options.nms_radius_px = radius;
    const auto keypoints = GridDetector(options).Detect(image_, {});
    ASSERT_TRUE(keypoints.ok());
    EXPECT_GE(MinPairwiseDistance(Points(*keypoints)), radius);
    EXPECT_LE(keypoints->size(), 700u);
  }
  // At 15 px, 700 points cannot fit: fewer, never closer.
  GridDetectorOptions options;
  options.nms_radius_px = 15.0;
  EXPECT_LT(GridDetector(options).Detect(image_, {})->size(), 700u);
}

TEST_F(GridDetectorTest, BlankImageGivesNoKeypoints) {
  const cv::Mat blank(480, 752, CV_8UC1, cv::Scalar(128));
  const auto keypoints = GridDetector(GridDetectorOptions{}).Detect(blank, {});
  ASSERT_TRUE(keypoints.ok());
  EXPECT_TRUE(keypoints->empty());
}

TEST(GridDetectorInputTest, RejectsColourImages) {
  const cv::Mat colour(48, 64, CV_8UC3, cv::Scalar(0, 0, 0));
  const auto keypoints = GridDetector(GridDetectorOptions{}).Detect(colour, {});
  ASSERT_FALSE(keypoints.ok());
  EXPECT_EQ(
      keypoints.status().message(),
      "GridDetector::Detect: expected a non-empty 8-bit grey image, got 64x48 of OpenCV type 16");
}

TEST(GridDetectorOptionsTest, ValidateNamesTheField) {
  GridDetectorOptions options;
  EXPECT_TRUE(options.Validate().ok());
  options.grid_cols = 0;
  EXPECT_EQ(options.Validate().message(), "GridDetectorOptions.grid_cols: expected >= 1, got 0");
  options = GridDetectorOptions();
  options.min_fast_threshold = 30;
  EXPECT_EQ(options.Validate().message(),
            "GridDetectorOptions.min_fast_threshold: expected in [1, fast_threshold], got 30");
  options = GridDetectorOptions();
  options.border_px = 2;
  EXPECT_EQ(options.Validate().message(),
            "GridDetectorOptions.border_px: expected >= 3 (FAST's circle), got 2");
}

}  // namespace
}  // namespace longmap::features
