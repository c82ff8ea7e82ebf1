#pragma once

// A robust rigid transform from many noisy estimates of it (maplab's anchoring RANSAC,
// map-anchoring.cc): each localized frame of mission B against mission A gives one estimate of
// T_G_MB, most of them right up to noise and drift, some wrong (a frame matched to a look-alike
// place). One estimate is a minimal sample, so a hypothesis is an estimate itself (projected onto
// yaw + translation for gravity-aligned missions), and its inliers are the estimates within
// max_translation_m and max_rotation_deg of it. With no more estimates than max_iterations every
// estimate is tried (exhaustive: deterministic and never worse than sampling); otherwise
// max_iterations are drawn with a seeded generator.
//
// Refinement on the inliers: generalized least squares on the tangent space,
//   min_x sum_i r_i^T W_i r_i,   r_i = Log((T Exp(S x))^-1 T_i),   W_i = (Sigma_i + Sigma_floor)^-1
// by Gauss-Newton with dr_i/dx ~= -S (the residuals are small at an inlier set), i.e.
//   x = (S^T (sum W_i) S)^-1 S^T sum W_i r_i,   T <- T Exp(S x),
// where S selects the free directions: all six, or [rho; phi_z] for yaw + translation (with a
// yaw-only T, Exp([rho; 0, 0, phi_z]) is a yaw rotation and a translation, so T stays in that
// set). Sigma_floor keeps a few over-confident estimates from deciding alone: the per-frame
// covariance from PnP ignores the drift of the query mission, which dominates in practice.
// Covariance of x: (S^T sum W_i S)^-1, scaled by the reduced chi-square when the scatter is wider
// than the stated covariances say (Birge ratio), embedded in 6x6 with zeros for fixed directions.

#include <cstdint>
#include <span>
#include <vector>

#include "shared/core/se3.h"
#include "shared/core/status.h"

namespace longmap::alignment {

struct TransformEstimate {
  core::SE3 T;                                                   // one estimate of the transform
  core::Matrix6d covariance = core::Matrix6d::Identity() * 1e-4;  // of xi in T Exp(xi), [rho; phi]
};

struct TransformRansacOptions {
  int max_iterations = 2000;      // hypotheses at most (maplab: 2000)
  double max_translation_m = 2.0;  // inlier gate on the position difference, m (maplab: 2 m)
  double max_rotation_deg = 10.0;  // inlier gate on the rotation angle, deg (maplab: 0.174 rad)
  double min_inlier_ratio = 0.2;   // accept with this fraction of the estimates (maplab: 0.2)
  int min_inliers = 3;             // ... and at least this many inliers
  bool yaw_only = true;            // yaw + translation (gravity-aligned missions); false: 6-DoF
  double floor_translation_sigma_m = 0.05;  // Sigma_floor, m per axis
  double floor_rotation_sigma_deg = 0.5;    // Sigma_floor, deg per axis
  int refinement_iterations = 10;  // Gauss-Newton iterations at most
  uint64_t seed = 1;               // for sampling when there are more estimates than iterations

  core::Status Validate() const;
};

struct TransformRansacResult {
  bool accepted = false;
  core::SE3 T;  // the refined transform (the best hypothesis when not accepted)
  core::Matrix6d covariance = core::Matrix6d::Zero();  // of xi in T Exp(xi), [rho; phi]
  std::vector<uint32_t> inliers;  // estimate indices, ascending
  double inlier_ratio = 0.0;
  int hypotheses = 0;
};

// Fails on invalid options (the message names the field and its value).
core::Expected<TransformRansacResult> EstimateTransformRansac(
    std::span<const TransformEstimate> estimates, const TransformRansacOptions& options);

// The yaw-and-translation part of T: rotation RotationZ(YawOf(R)), same translation.
core::SE3 ProjectToYaw(const core::SE3& T);

}  // namespace longmap::alignment
