#pragma once

// BRISK descriptors (Leutenegger et al. 2011; OpenCV's cv::BRISK): 512 bits = 64 bytes, compared
// by Hamming distance. Computed only where they are needed (keyframes, map landmarks, localization
// queries), never for every tracked frame: KLT does the frame-to-frame work.
//
// BRISK samples a smoothed pattern around the keypoint at its scale and rotates it by the
// keypoint's orientation (from the pattern's long-distance gradient pairs), so a keypoint too
// close to the border has no descriptor (at the finest scale and pattern_scale 1: closer than
// 13 px, GridDetectorOptions::border_px's default): OpenCV silently drops those. Here every
// input keeps its index: valid[i] says whether row i of `descriptors` is real, invalid rows are
// zero, and the caller decides (the map stores no landmark without a descriptor).

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "shared/core/status.h"

namespace longmap::features {

inline constexpr int kBriskDescriptorBytes = 64;

struct BriskDescriberOptions {
  float pattern_scale = 1.0f;     // BRISK sampling pattern scale (1 = OpenCV's default pattern)
  float keypoint_size_px = 7.0f;  // size given to points without one (px); 7 = FAST's circle,
                                  // BRISK's finest scale

  core::Status Validate() const;
};

struct BriskDescriptors {
  cv::Mat descriptors;           // N x 64 CV_8UC1, row i for input i (zero where !valid[i])
  std::vector<uint8_t> valid;    // 1 where BRISK could describe input i
  std::vector<float> size_px;    // keypoint size BRISK used (px), the scale of the descriptor
  std::vector<float> angle_deg;  // orientation BRISK assigned, [0, 360) deg; -1 where invalid
  int num_valid = 0;
};

// Construction builds BRISK's rotated-pattern lookup tables (~0.1 s): create one per session.
class BriskDescriber {
 public:
  // Aborts on invalid options (validate them at the edge).
  explicit BriskDescriber(const BriskDescriberOptions& options = {});

  // Descriptors of keypoints in a CV_8UC1 image. KeyPoint::size selects BRISK's scale (<= 0 uses
  // keypoint_size_px); the angle BRISK assigns overwrites KeyPoint::angle.
  core::Expected<BriskDescriptors> Describe(const cv::Mat& image,
                                            const std::vector<cv::KeyPoint>& keypoints) const;
  // Same for bare points (tracked features), all at keypoint_size_px.
  core::Expected<BriskDescriptors> Describe(const cv::Mat& image,
                                            const std::vector<cv::Point2f>& points) const;

  // Hamming distance of two 64-byte descriptors (rows of BriskDescriptors::descriptors).
  static int Distance(const uint8_t* a, const uint8_t* b);

 private:
  BriskDescriberOptions options_;
  cv::Ptr<cv::BRISK> brisk_;
};

}  // namespace longmap::features
