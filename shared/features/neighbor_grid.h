#pragma once

// Fixed-radius neighbour queries for non-maximum suppression: a bucket grid with cells of the
// radius' size, so the points within the radius of p lie in p's cell and its 8 neighbours. Buckets
// are singly linked lists threaded through one array (head per cell, next per point): building
// it for ~700 points allocates three vectors and no per-cell containers.

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core/types.hpp>

namespace longmap::features {

class NeighborGrid {
 public:
  // Points may lie anywhere; those outside width x height fall into the border cells.
  NeighborGrid(int width, int height, double radius_px)
      : radius_sq_(radius_px * radius_px),
        inv_cell_(radius_px > 0.0 ? 1.0 / radius_px : 0.0),
        cols_(std::max(1, static_cast<int>(std::ceil(width * inv_cell_)))),
        rows_(std::max(1, static_cast<int>(std::ceil(height * inv_cell_)))),
        head_(static_cast<size_t>(cols_) * rows_, -1) {}

  void Insert(const cv::Point2f& p) {
    const int cell = Cell(Col(p.x), Row(p.y));
    points_.push_back(p);
    next_.push_back(head_[cell]);
    head_[cell] = static_cast<int>(points_.size()) - 1;
  }

  // True when a stored point is strictly closer than the radius to p.
  bool HasNeighbor(const cv::Point2f& p) const {
    if (radius_sq_ <= 0.0) return false;
    const int c0 = Col(p.x), r0 = Row(p.y);
    for (int r = std::max(0, r0 - 1); r <= std::min(rows_ - 1, r0 + 1); ++r) {
      for (int c = std::max(0, c0 - 1); c <= std::min(cols_ - 1, c0 + 1); ++c) {
        for (int i = head_[Cell(c, r)]; i >= 0; i = next_[i]) {
          const double dx = points_[i].x - p.x, dy = points_[i].y - p.y;
          if (dx * dx + dy * dy < radius_sq_) return true;
        }
      }
    }
    return false;
  }

 private:
  int Col(float x) const { return std::clamp(static_cast<int>(x * inv_cell_), 0, cols_ - 1); }
  int Row(float y) const { return std::clamp(static_cast<int>(y * inv_cell_), 0, rows_ - 1); }
  int Cell(int c, int r) const { return r * cols_ + c; }

  double radius_sq_;
  double inv_cell_;
  int cols_;
  int rows_;
  std::vector<int> head_;
  std::vector<int> next_;
  std::vector<cv::Point2f> points_;
};

}  // namespace longmap::features
