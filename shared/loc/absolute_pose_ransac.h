#pragma once

// Absolute camera pose from 2D-3D correspondences: P3P (p3p.h) in RANSAC, then refinement
// (pose_refinement.h) on the inliers, then acceptance. Everything is on unit bearings, so any
// camera model works, fisheye included.
//
// Inlier test, as maplab (OpenGV's absolute-pose model): 1 - f . n < 1 - cos(atan(sigma / f_px)),
// with f the measured bearing, n the unit direction to the transformed point, sigma the pixel
// noise and f_px the focal length: "within sigma pixels" turned into an angle.
// Iterations adapt to the best inlier ratio w found so far: N = log(1 - p) / log(1 - w^3), capped.
// When several correspondences share a query keypoint (k neighbours per keypoint), a keypoint
// counts once: inlier counts and ratios are over distinct keypoints (maplab: "counted after
// keeping the best structure match per keypoint").

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/status.h"

namespace longmap::loc {

struct AbsolutePoseRansacOptions {
  double pixel_sigma = 2.0;        // inlier threshold, px (maplab lc_ransac_pixel_sigma)
  double focal_length_px = 460.0;  // converts the threshold to an angle; set from the camera
  int max_iterations = 1000;       // cap (maplab: 100 fixed; adaptive here, see above)
  double confidence = 0.999;       // probability of drawing one all-inlier sample
  int min_inliers = 10;            // accept with at least this many inlier keypoints (maplab)
  double min_inlier_ratio = 0.2;   // ... and this fraction of the distinct keypoints (maplab)
  bool refine = true;              // LM refinement on the inliers, then inliers re-collected
  uint64_t seed = 42;              // sampling seed: the same input gives the same pose
  core::Status Validate() const;
  double ThresholdAngleCost() const;  // 1 - cos(atan(sigma / f))
};

enum class PoseOutcome {
  kAccepted,
  kTooFewCorrespondences,  // fewer than 3 distinct keypoints, or fewer than min_inliers
  kNoHypothesis,           // every sample was degenerate
  kTooFewInliers,
  kLowInlierRatio,
};
const char* PoseOutcomeName(PoseOutcome outcome);

struct AbsolutePoseResult {
  PoseOutcome outcome = PoseOutcome::kTooFewCorrespondences;
  core::SE3 T_G_C;                   // best pose even when rejected (for diagnostics)
  std::vector<uint32_t> inliers;     // correspondence indices, one per inlier keypoint
  int num_keypoints = 0;             // distinct keypoints among the correspondences
  double inlier_ratio = 0.0;         // inliers.size() / num_keypoints
  core::Matrix6d covariance = core::Matrix6d::Zero();  // of xi in T_G_C * Exp(xi), [rho; phi]
  bool covariance_valid = false;
  int iterations = 0;
  bool accepted() const { return outcome == PoseOutcome::kAccepted; }
};

// bearings_C[i] (unit, camera frame) observes points_G[i]; keypoint_of[i] names the query keypoint
// (non-decreasing; empty = every correspondence is its own keypoint).
AbsolutePoseResult EstimateAbsolutePose(std::span<const Eigen::Vector3d> bearings_C,
                                        std::span<const Eigen::Vector3d> points_G,
                                        std::span<const uint32_t> keypoint_of,
                                        const AbsolutePoseRansacOptions& options);

}  // namespace longmap::loc
