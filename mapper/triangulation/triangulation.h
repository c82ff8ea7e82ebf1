#pragma once

// Retriangulation of landmarks from all their observations, then a quality update (maplab's
// `rtl`, which is linear only; here a nonlinear refinement follows).
//
// Linear N-view step, on bearings: each observation gives a camera centre c_i and a unit ray b_i
// (Camera::Unproject, rotated into the landmark's mission frame). The point nearest to all rays in
// the least-squares sense solves
//     sum_i (I - b_i b_i^T) X = sum_i (I - b_i b_i^T) c_i,
// the same normal equations as aslam's linearTriangulateFromNViews. It is rejected when the 3x3
// matrix is near-singular (rays nearly parallel) or the point lies behind a camera.
// Refinement: Levenberg-Marquardt on the reprojection errors r_i = (pi(T_C_M X) - uv_i) / sigma_i,
// with J_i = d pi / d p_C * R_C_M (Camera::Project's Jacobian). Three unknowns per landmark, so a
// hand-written 3x3 solve beats building a Ceres problem per point.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "mapper/landmark_quality/landmark_quality.h"
#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::triangulation {

struct TriangulationOptions {
  int min_observations = 2;          // maplab's minimum for rtl
  int max_iterations = 10;           // LM iterations of the refinement
  double min_ray_angle_deg = 0.1;    // deg; the linear step fails with less parallax than this
  landmark_quality::LandmarkQualityOptions quality;    // applied after retriangulation

  core::Status Validate() const;
};

// The least-squares intersection of rays c_i + s b_i (b_i unit), or nullopt if they are (near)
// parallel: the smallest eigenvalue of sum (I - b b^T) below what min_ray_angle_deg implies.
std::optional<Eigen::Vector3d> TriangulateRays(const std::vector<Eigen::Vector3d>& centres,
                                               const std::vector<Eigen::Vector3d>& bearings,
                                               double min_ray_angle_deg = 0.1);

struct RetriangulationResult {
  int64_t triangulated = 0;
  int64_t failed = 0;  // too few observations or degenerate rays: position left unchanged
  int64_t good = 0;    // quality after the update
  int64_t bad = 0;
  double mean_reprojection_error_px = 0.0;  // after refinement, over triangulated landmarks
};

// Retriangulates every landmark (in its mission frame) and re-evaluates every landmark's quality.
// `progress` counts landmarks.
core::Expected<RetriangulationResult> RetriangulateLandmarks(map::Map* map,
                                                             const TriangulationOptions& options,
                                                             core::ProgressReporter* progress = nullptr);

}  // namespace longmap::triangulation
