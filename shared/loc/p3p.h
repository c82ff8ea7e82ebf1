#pragma once

// Minimal absolute pose from three bearing <-> point correspondences, after Lambda Twist
// (Persson & Nordberg, ECCV 2018). Works on unit bearing vectors, so it serves any camera model,
// including fisheye rays more than 90 degrees off the optical axis.
//
// With unknown depths lambda_i along unit bearings y_i of world points x_i, rigidity gives
//   Lambda^T M_ij Lambda = a_ij = |x_i - x_j|^2,   M_ij = e_i e_i^T + e_j e_j^T - b_ij (e_i e_j^T
//   + e_j e_i^T),  b_ij = y_i . y_j.
// Eliminating the right-hand sides gives two homogeneous conics, D1 = a23 M12 - a12 M23 and
// D2 = a23 M13 - a13 M23, with Lambda^T D Lambda = 0. A degenerate member D0 = D1 + gamma D2 of
// their pencil (det(D0) = 0, a cubic in gamma) factors into two real lines through the solutions:
// with eigenpairs (s_p > 0, e_p), (s_n < 0, e_n) of D0, s_p (e_p.L)^2 + s_n (e_n.L)^2 = 0 means
// (e_p -+ sqrt(-s_n / s_p) e_n) . Lambda = 0. On each line D1 restricts to a 2x2 quadratic form
// whose roots are the depth directions; the scale comes from the a_ij, a few Gauss-Newton steps
// polish the depths, and the pose aligns the camera-frame triangle lambda_i y_i with x_i.
// Where the paper uses closed-form cubic and eigenvector formulas, this uses Eigen's 3x3
// eigensolver: slower by a microsecond, simpler to trust.

#include <array>

#include <Eigen/Core>

namespace longmap::loc {

// R_C_W, t_C_W with bearing_i ~ R_C_W * p_W_i + t_C_W (positive depth).
struct CameraPose {
  Eigen::Matrix3d R_C_W;
  Eigen::Vector3d t_C_W;
};

struct P3PSolutions {
  std::array<CameraPose, 4> poses;
  int count = 0;
};

// bearings_C: unit vectors in the camera frame; points_W: the matching world points. Returns
// every real solution with positive depths (up to 4); none for degenerate input (collinear
// points, coincident bearings).
P3PSolutions SolveP3P(const std::array<Eigen::Vector3d, 3>& bearings_C,
                      const std::array<Eigen::Vector3d, 3>& points_W);

}  // namespace longmap::loc
