#pragma once

// Nonlinear refinement of a camera pose from 2D-3D correspondences, on the angular error of unit
// bearings so that it serves every camera model (maplab refines nothing by default; we do, since
// a refined pose with a covariance is what the fusion downstream needs).
//
// Residual of a measured unit bearing f (camera frame) and a world point p_G, for T_G_C:
//   p_C = T_G_C^-1 p_G,   n = p_C / |p_C|,   r = B^T n   (2-vector, ~ radians)
// where B (3x2) is an orthonormal basis of the tangent plane at f, so r = 0 iff n = f and |r| is
// sin(angle) for small angles. Perturbation on the right: T_G_C <- T_G_C * Exp(xi), xi = [rho;
// phi] (core::SE3 order), which gives p_C <- Exp(-xi) p_C ~ p_C - rho + Hat(p_C) phi and
//   dr/dxi = B^T (I - n n^T) / |p_C| * [-I, Hat(p_C)].
// Levenberg-Marquardt on sum |r|^2; the covariance of xi is sigma^2 (J^T J)^-1 with sigma the
// bearing noise in radians (atan(pixel_sigma / focal_length)).

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"

namespace longmap::loc {

// Columns span the plane orthogonal to unit vector f.
Eigen::Matrix<double, 3, 2> TangentBasis(const Eigen::Vector3d& f);

// r = B^T normalize(T_G_C^-1 p_G); *J (if given) = dr/dxi as above. Returns false when p_G sits on
// the camera centre (no bearing).
bool BearingResidual(const core::SE3& T_G_C, const Eigen::Matrix<double, 3, 2>& basis,
                     const Eigen::Vector3d& p_G, Eigen::Vector2d* r,
                     Eigen::Matrix<double, 2, 6>* J = nullptr);

struct PoseRefinementOptions {
  int max_iterations = 10;           // LM iterations
  double min_step = 1e-10;           // stop when |xi| falls below (rad, m)
  double bearing_sigma_rad = 2.0 / 460.0;  // measurement noise for the covariance
};

struct PoseRefinementResult {
  core::SE3 T_G_C;
  core::Matrix6d covariance = core::Matrix6d::Zero();  // of xi (right perturbation of T_G_C)
  double initial_cost = 0.0;   // sum |r|^2 (rad^2)
  double final_cost = 0.0;
  int iterations = 0;
  bool covariance_valid = false;  // J^T J was invertible
};

// Refines T_G_C on the correspondences bearings_C[i] <-> points_G[i] for i in `indices`.
PoseRefinementResult RefinePose(const core::SE3& T_G_C, std::span<const Eigen::Vector3d> bearings_C,
                                std::span<const Eigen::Vector3d> points_G,
                                std::span<const uint32_t> indices,
                                const PoseRefinementOptions& options);

}  // namespace longmap::loc
