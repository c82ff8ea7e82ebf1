#pragma once

// Pyramidal Lucas-Kanade tracking (cv::calcOpticalFlowPyrLK, Bouguet's implementation) of points
// from one image to another, with a forward-backward check (Kalal et al. 2010): a point tracked
// from A to B is tracked back from B to A and kept only if it returns within
// max_forward_backward_error_px of where it started. That rejects the failures KLT itself does not
// report: occlusion boundaries, repetitive texture, drift on edges.
//
// An initial guess per point (an IMU-rotation prediction, rotation_prediction.h; a depth prior in
// stereo) starts the coarsest level there instead of at the old position, so fast rotations need
// fewer pyramid levels. The backward pass is seeded symmetrically (the forward result minus the
// predicted flow), so it has to find its way back on its own.

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "shared/core/status.h"
#include "shared/features/image_pyramid.h"

namespace longmap::features {

// Defaults from a sweep on 752x480 textured frames (tests/unit/features/textured_scene.h), 700
// points, forward-backward on, one core, CPU ms on the shared dev machine: the cost grows with the
// window area (9 / 11 / 15 / 21 px at levels 0-2: 2.0 / 3.3 / 6.4 / 9.8 ms) and the number of
// levels (11 px over 0-1 / 0-2 / 0-3: 2.4 / 3.3 / 4.3 ms); the iteration cap hardly matters
// (KLT converges in a few), and every window was within 0.025 px median error there. 9 px over
// levels 0-2 reaches +-18 px from the seed: plenty when the IMU seeds it, fine at 20 Hz without.
// 9 px rather than 11 px: in the VIO (vio_bench --dataset, a 60 s sim city stereo session) it
// cut the front end from 7.9 to 6.7 ms per frame at an ATE of 0.047 % of the distance instead
// of 0.041 %. features_bench's BM_TrackKlt measures the default.
struct KltOptions {
  int window_size_px = 9;    // integration window per level (px, odd); <= the pyramids'
  int max_level = 2;         // coarsest pyramid level used (0-based); capped by the pyramids
  int max_iterations = 30;   // Gauss-Newton iterations per level (count)
  double epsilon_px = 0.01;  // stop when an update is shorter than this (px)
  double min_eigen_threshold = 1e-4;  // OpenCV's minEigThreshold: the smaller eigenvalue of the
                                      // window's gradient matrix / window area; below: lost
  double max_forward_backward_error_px = 0.5;  // round-trip distance limit (px); <= 0 disables
                                               // the backward pass
  double border_px = 2.0;  // a tracked point closer than this to the border is dropped (px)

  core::Status Validate() const;
};

enum class KltOutcome : uint8_t {
  kTracked = 0,
  kLost,             // KLT did not converge, or the window lacked texture
  kOutOfImage,       // converged outside the image (minus border_px)
  kForwardBackward,  // the backward track did not return
};

struct KltResult {
  std::vector<cv::Point2f> points;   // position in the target image (meaningful if kTracked)
  std::vector<KltOutcome> outcomes;  // one per input point
  int num_tracked = 0;
  int num_lost = 0;
  int num_out_of_image = 0;
  int num_forward_backward = 0;

  bool tracked(size_t i) const { return outcomes[i] == KltOutcome::kTracked; }
};

// The pyramid options that serve these KLT options.
inline ImagePyramidOptions PyramidOptionsFor(const KltOptions& options) {
  return {options.window_size_px, options.max_level};
}

// Tracks `points` (px in `from`) into `to`. `initial_guess` (px in `to`, one per point) seeds the
// search when given. Errors: pyramids of different sizes, a window larger than a pyramid was built
// for, a guess vector of the wrong length, invalid options.
core::Expected<KltResult> TrackKlt(const ImagePyramid& from, const ImagePyramid& to,
                                   const std::vector<cv::Point2f>& points,
                                   const std::vector<cv::Point2f>* initial_guess,
                                   const KltOptions& options);

}  // namespace longmap::features
