#pragma once

// An image with its KLT pyramid (cv::buildOpticalFlowPyramid with precomputed gradients), built
// once per image and reused by every KLT call that touches the image: frame-to-frame tracking uses
// it as the new frame now and as the old frame next time, stereo matching as the left image, and
// the forward-backward check needs the gradients of both images of a pair.

#include <vector>

#include <opencv2/core.hpp>

#include "shared/core/status.h"

namespace longmap::features {

struct ImagePyramidOptions {
  int window_size_px = 11;  // largest KLT window this pyramid serves (px, odd): sets the padding
  int max_level = 3;        // 0-based coarsest level; each level halves the resolution

  core::Status Validate() const;
};

class ImagePyramid {
 public:
  ImagePyramid() = default;

  // Copies the image (callers may reuse their buffer). CV_8UC1, non-empty.
  static core::Expected<ImagePyramid> Build(const cv::Mat& image,
                                            const ImagePyramidOptions& options = {});

  bool empty() const { return levels_.empty(); }
  // Level 0 (a view into the padded pyramid buffer: a normal CV_8UC1 image).
  const cv::Mat& image() const { return levels_.front(); }
  int width() const { return empty() ? 0 : image().cols; }
  int height() const { return empty() ? 0 : image().rows; }
  // OpenCV's layout: image, gradients, image, gradients, ... as calcOpticalFlowPyrLK takes it.
  const std::vector<cv::Mat>& levels() const { return levels_; }
  const ImagePyramidOptions& options() const { return options_; }
  int num_levels() const { return num_levels_; }

 private:
  std::vector<cv::Mat> levels_;
  ImagePyramidOptions options_;
  int num_levels_ = 0;
};

}  // namespace longmap::features
