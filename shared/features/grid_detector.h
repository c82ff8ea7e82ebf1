#pragma once

// Keypoint detection with a spatial budget, the way a VIO front end needs it: FAST corners, spread
// over a grid of cells with a fixed capacity each, at least nms_radius_px apart, and placed where
// the tracks are not. Tracks that survive from the previous frame are given: they count against
// their cell's capacity and suppress new corners around them, and new corners go to the emptiest
// cells first. This keeps long tracks (the estimator's best constraints) and spends the budget on
// the parts of the image that have none (maplab's defaults: 700 features, 4x2 cells, radius 8 px).
//
// Cell capacities: cell c (row-major) holds floor(N / C) + (c < N mod C ? 1 : 0) features, N =
// max_features, C = grid_cols * grid_rows, so the capacities sum to exactly N. Existing tracks are
// never dropped here, even when a cell is over capacity (that is the tracker's decision).
//
// Detection: FAST in each cell that has room left, at fast_threshold; a cell that does not get
// enough candidates is searched again at min_fast_threshold (low contrast: lighting change,
// blur). Full cells cost nothing, so refilling a well-tracked image is cheap.

#include <vector>

#include <opencv2/core.hpp>

#include "shared/core/status.h"

namespace longmap::features {

struct GridDetectorOptions {
  int max_features = 700;      // budget per image, tracked + new (count)
  int grid_cols = 4;           // cells across the image width (count)
  int grid_rows = 2;           // cells across the image height (count)
  double nms_radius_px = 8.0;  // minimum distance between a new corner and any other feature (px)
  int fast_threshold = 20;     // FAST intensity threshold of the first pass (grey levels)
  int min_fast_threshold = 7;  // FAST threshold of the retry in short cells (grey levels); <=
                               // fast_threshold; equal disables the retry
  int border_px = 13;          // no new corner closer than this to the image border (px); >= 3
                               // (FAST's circle); 13 is what BRISK needs at its finest scale

  core::Status Validate() const;
};

struct DetectionStats {
  int num_existing = 0;    // features passed in
  int num_candidates = 0;  // FAST corners found in the cells searched
  int num_new = 0;         // corners returned
  int num_retried_cells = 0;
};

class GridDetector {
 public:
  // Aborts on invalid options (validate them at the edge).
  explicit GridDetector(const GridDetectorOptions& options);

  // New keypoints for a CV_8UC1 image, strongest first within each cell's fill order; `existing`
  // are the tracked features of this image (px). KeyPoint::response is the FAST score, size 7 px
  // (FAST's circle diameter; BRISK maps it to its finest scale), angle -1 (not computed).
  // An empty or non-8-bit-grey image is an error.
  core::Expected<std::vector<cv::KeyPoint>> Detect(const cv::Mat& image,
                                                   const std::vector<cv::Point2f>& existing,
                                                   DetectionStats* stats = nullptr) const;

  // Capacity of cell c (row-major) and the cell of a pixel, for an image of width x height.
  int CellCapacity(int cell) const;
  int CellOf(const cv::Point2f& p, int width, int height) const;

  const GridDetectorOptions& options() const { return options_; }

 private:
  GridDetectorOptions options_;
};

}  // namespace longmap::features
