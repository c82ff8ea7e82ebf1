#include "shared/features/grid_detector.h"

#include <algorithm>
#include <string>

#include <opencv2/features2d.hpp>

#include "shared/core/check.h"
#include "shared/core/text.h"
#include "shared/features/neighbor_grid.h"

namespace longmap::features {
namespace {

core::Status Invalid(const std::string& field, const std::string& expected, double value) {
  return core::InvalidArgument("GridDetectorOptions." + field + ": expected " + expected +
                               ", got " + core::FormatDouble(value));
}

// FAST corners inside `area` (image coordinates). FAST needs a 3-pixel ring around each tested
// pixel, so it runs on `area` grown by 3 px (within the image) and keeps the corners in `area`.
void FastInArea(const cv::Mat& image, const cv::Rect& area, int threshold,
                std::vector<cv::KeyPoint>* corners) {
  constexpr int kFastRing = 3;
  const cv::Rect grown = cv::Rect(area.x - kFastRing, area.y - kFastRing,
                                  area.width + 2 * kFastRing, area.height + 2 * kFastRing) &
                         cv::Rect(0, 0, image.cols, image.rows);
  std::vector<cv::KeyPoint> found;
  cv::FAST(image(grown), found, threshold, /*nonmaxSuppression=*/true);
  corners->clear();
  for (cv::KeyPoint& k : found) {
    k.pt.x += static_cast<float>(grown.x);
    k.pt.y += static_cast<float>(grown.y);
    if (area.contains(cv::Point(static_cast<int>(k.pt.x), static_cast<int>(k.pt.y)))) {
      corners->push_back(k);
    }
  }
}

}  // namespace

core::Status GridDetectorOptions::Validate() const {
  if (max_features < 1) return Invalid("max_features", ">= 1", max_features);
  if (grid_cols < 1) return Invalid("grid_cols", ">= 1", grid_cols);
  if (grid_rows < 1) return Invalid("grid_rows", ">= 1", grid_rows);
  if (!(nms_radius_px >= 0.0 && nms_radius_px < 1e4)) {
    return Invalid("nms_radius_px", "a radius in [0, 1e4) px", nms_radius_px);
  }
  if (fast_threshold < 1 || fast_threshold > 254) {
    return Invalid("fast_threshold", "in [1, 254]", fast_threshold);
  }
  if (min_fast_threshold < 1 || min_fast_threshold > fast_threshold) {
    return Invalid("min_fast_threshold", "in [1, fast_threshold]", min_fast_threshold);
  }
  if (border_px < 3) return Invalid("border_px", ">= 3 (FAST's circle)", border_px);
  return core::Status::Ok();
}

GridDetector::GridDetector(const GridDetectorOptions& options) : options_(options) {
  const core::Status status = options_.Validate();
  LONGMAP_CHECK(status.ok(), status.ToString());
}

int GridDetector::CellCapacity(int cell) const {
  const int num_cells = options_.grid_cols * options_.grid_rows;
  return options_.max_features / num_cells + (cell < options_.max_features % num_cells ? 1 : 0);
}

int GridDetector::CellOf(const cv::Point2f& p, int width, int height) const {
  const int col =
      std::clamp(static_cast<int>(p.x * options_.grid_cols / width), 0, options_.grid_cols - 1);
  const int row =
      std::clamp(static_cast<int>(p.y * options_.grid_rows / height), 0, options_.grid_rows - 1);
  return row * options_.grid_cols + col;
}

core::Expected<std::vector<cv::KeyPoint>> GridDetector::Detect(
    const cv::Mat& image, const std::vector<cv::Point2f>& existing, DetectionStats* stats) const {
  if (image.empty() || image.type() != CV_8UC1) {
    return core::InvalidArgument(
        "GridDetector::Detect: expected a non-empty 8-bit grey image, got " +
        std::to_string(image.cols) + "x" + std::to_string(image.rows) + " of OpenCV type " +
        std::to_string(image.type()));
  }
  DetectionStats local_stats;
  DetectionStats& st = stats != nullptr ? *stats : local_stats;
  st = DetectionStats();
  st.num_existing = static_cast<int>(existing.size());

  const int width = image.cols, height = image.rows;
  const int num_cells = options_.grid_cols * options_.grid_rows;
  const int budget = options_.max_features - static_cast<int>(existing.size());
  std::vector<cv::KeyPoint> result;
  const cv::Rect interior(options_.border_px, options_.border_px, width - 2 * options_.border_px,
                          height - 2 * options_.border_px);
  if (budget <= 0 || interior.width <= 0 || interior.height <= 0) return result;

  std::vector<int> count(num_cells, 0);
  NeighborGrid taken(width, height, options_.nms_radius_px);
  for (const cv::Point2f& p : existing) {
    ++count[CellOf(p, width, height)];
    taken.Insert(p);
  }

  // FAST runs only in cells with room left (in a tracking steady state, a few), first at
  // fast_threshold, again at min_fast_threshold when that finds too few. A cell's rectangle is
  // the set of pixels CellOf maps to it: col = floor(x * cols / width).
  std::vector<std::vector<cv::KeyPoint>> candidates(num_cells);
  const auto edge = [](int i, int n, int size) { return (i * size + n - 1) / n; };
  try {
    for (int cell = 0; cell < num_cells; ++cell) {
      const int need = CellCapacity(cell) - count[cell];
      if (need <= 0) continue;
      const int col = cell % options_.grid_cols, row = cell / options_.grid_cols;
      const int x0 = edge(col, options_.grid_cols, width);
      const int x1 = edge(col + 1, options_.grid_cols, width);
      const int y0 = edge(row, options_.grid_rows, height);
      const int y1 = edge(row + 1, options_.grid_rows, height);
      const cv::Rect area = cv::Rect(x0, y0, x1 - x0, y1 - y0) & interior;
      if (area.empty()) continue;
      FastInArea(image, area, options_.fast_threshold, &candidates[cell]);
      if (static_cast<int>(candidates[cell].size()) < need &&
          options_.min_fast_threshold < options_.fast_threshold) {
        FastInArea(image, area, options_.min_fast_threshold, &candidates[cell]);
        ++st.num_retried_cells;
      }
    }
  } catch (const cv::Exception& e) {
    return core::InvalidArgument(std::string("GridDetector::Detect: OpenCV FAST failed: ") +
                                 e.what());
  }
  for (auto& cell_candidates : candidates) {
    st.num_candidates += static_cast<int>(cell_candidates.size());
    std::stable_sort(
        cell_candidates.begin(), cell_candidates.end(),
        [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
  }

  // Fill: always the cell with the fewest features that still has room and candidates, its
  // strongest candidate that no feature suppresses.
  std::vector<size_t> cursor(num_cells, 0);
  std::vector<bool> open(num_cells);
  for (int cell = 0; cell < num_cells; ++cell) {
    open[cell] = count[cell] < CellCapacity(cell) && !candidates[cell].empty();
  }
  while (static_cast<int>(result.size()) < budget) {
    int best = -1;
    for (int cell = 0; cell < num_cells; ++cell) {
      if (open[cell] && (best < 0 || count[cell] < count[best])) best = cell;
    }
    if (best < 0) break;
    std::vector<cv::KeyPoint>& list = candidates[best];
    bool added = false;
    while (!added && cursor[best] < list.size()) {
      const cv::KeyPoint& k = list[cursor[best]++];
      if (taken.HasNeighbor(k.pt)) continue;
      taken.Insert(k.pt);
      result.push_back(k);
      ++count[best];
      added = true;
    }
    if (!added || count[best] >= CellCapacity(best) || cursor[best] >= list.size()) {
      open[best] = false;
    }
  }
  st.num_new = static_cast<int>(result.size());
  return result;
}

}  // namespace longmap::features
