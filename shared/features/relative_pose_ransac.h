#pragma once

// Outlier rejection for frame-to-frame correspondences: RANSAC on the epipolar constraint of unit
// bearings (epipolar.h), so it works through any camera model. Two estimators:
//
//  - TwoPointRansac: the relative rotation is known (IMU gyro integration), only the translation
//    direction is unknown (maplab's choice, after Kneip et al.). Each correspondence gives one
//    linear constraint on t,
//        t . m_k = 0,   m_k = (R f0_k) x f1_k,
//    so two give t = m_i x m_j. For 99.9% confidence RANSAC needs 11 samples of two at 30%
//    outliers and 24 at 50%, against 38 and 218 samples of five. The hypothesis t = 0 (pure
//    rotation, error = angle between R f0 and f1) competes too, so a rotating, not translating,
//    camera keeps its tracks. Without parallax every t explains every inlier, so a translation
//    would win by the few outliers that happen to line up with it (1 px bands around random
//    4-20 px errors: ~5 of 60 outliers line up with a random baseline): it must explain
//    min_translation_support of all correspondences more than t = 0 to be believed. The winner is
//    refined by least squares: t = the eigenvector of sum_k m_k m_k^T with the smallest
//    eigenvalue, over its inliers.
//  - FivePointRansac: nothing known (no IMU). OpenCV's findEssentialMat (Nister's 5-point) on
//    the normalized image plane of the bearings with z > 0.1 (within 84 deg of the axis). OpenCV
//    returns the best minimal-sample E unrefined, so E is refined twice by the linear 8-point
//    fit on the inliers' bearings (min ||[f1_k^T (x) f0_k^T] vec(E)||, |E| = 1, projected onto
//    singular values (1, 1, 0)). Every correspondence, including the wide-angle ones left out of
//    the fit, is classified by its epipolar error under E: n = E f0 = t x R f0.
//
// Measured (features_bench BM_*PointRansac: 700 correspondences, 20% outliers 2-20 px off their
// epipolar plane, 0.3 px noise, one 20 Hz frame of motion = 1.6 cm and 0.4 deg at 2-20 m): the
// 2-point RANSAC takes 0.05 ms, keeps 97.7% of the inliers and rejects 100% of the outliers; the
// 5-point one takes 2.6 ms, keeps 85% and rejects 51%, because so short a baseline leaves E
// ill-conditioned (at 3x the baseline it keeps 98.6% and rejects 100%). Hence the tracker uses
// the 2-point version whenever the IMU gives the rotation. The 8-point refinement is kept only
// if it loses no inliers: on a planar scene the linear fit is degenerate.
//
// Tracks that disagree with the ego-motion (independently moving objects, KLT drifting along an
// edge) are rejected only when they leave their epipolar plane by more than the threshold; motion
// along the epipolar line is invisible to both (that is what the estimator's reprojection errors
// and robust loss are for).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "shared/core/status.h"

namespace longmap::features {

struct RelativePoseRansacOptions {
  double threshold_px = 1.0;  // epipolar error limit (px, converted with the mean focal length)
  double confidence = 0.999;  // probability of drawing one all-inlier sample (0..1)
  int max_iterations = 200;   // cap on RANSAC iterations (count)
  double min_translation_support = 0.05;  // TwoPointRansac: a translation must explain this
                                          // fraction of the correspondences (and at least 8)
                                          // more than pure rotation does
  // TwoPointRansac's sampling seed, so runs are reproducible (OpenCV's RANSAC inside
  // FivePointRansac always uses its own fixed seed).
  uint64_t seed = 1;

  core::Status Validate() const;
};

struct RelativePoseRansacResult {
  bool estimated = false;        // false: too few valid correspondences, nothing rejected
  std::vector<uint8_t> inliers;  // one per correspondence
  int num_inliers = 0;
  int iterations = 0;          // samples drawn (TwoPointRansac; OpenCV does not say)
  bool pure_rotation = false;  // the t = 0 hypothesis won (TwoPointRansac)
  Eigen::Vector3d t_dir_C1 = Eigen::Vector3d::Zero();  // unit t_C1_C0 up to sign; 0 if unknown
};

// bearings_C0[k], bearings_C1[k]: unit bearings of correspondence k (non-finite = invalid, an
// outlier); focal_px converts threshold_px to an angle. Needs >= 3 valid correspondences.
RelativePoseRansacResult TwoPointRansac(const std::vector<Eigen::Vector3d>& bearings_C0,
                                        const std::vector<Eigen::Vector3d>& bearings_C1,
                                        const Eigen::Matrix3d& R_C1_C0, double focal_px,
                                        const RelativePoseRansacOptions& options);

// Same without a rotation. Needs >= 6 valid correspondences within 84 deg of the optical axis.
// An error only when OpenCV throws.
core::Expected<RelativePoseRansacResult> FivePointRansac(
    const std::vector<Eigen::Vector3d>& bearings_C0,
    const std::vector<Eigen::Vector3d>& bearings_C1, double focal_px,
    const RelativePoseRansacOptions& options);

}  // namespace longmap::features
