#pragma once

// The residual of a relative-pose edge, its analytic Jacobians, and the pose-graph cost
//   F = 0.5 * sum_edges r^T Omega r
// with Omega the edge's information (PoseGraphEdge::information). See pose_graph.md.
//
// 3D: r = Log(Z^-1 * T_i^-1 * T_j) = [rho; phi] (core/se3.h's Log, translation part first), Z the
//     measured T_i_j. r = 0 when the poses agree with the measurement; for a measurement with
//     right-perturbation noise, T_i^-1 T_j = Z * Exp(xi), r = xi exactly, so a covariance stated
//     in that tangent space (map::RelativePoseEdge) inverts directly to Omega.
// 2D: r = [R(theta_z)^T (R(theta_i)^T (t_j - t_i) - t_z); wrap(theta_j - theta_i - theta_z)], the
//     translation and angle of Z^-1 * T_i^-1 * T_j in SE(2): g2o's EDGE_SE2 error, so costs match
//     g2o's chi2 on the same file.
//
// Jacobians are analytic, not Ceres autodiff: core::SE3 is not templated on the scalar (a Jet
// version of Log would duplicate core), and the closed forms below are short. Their correctness is
// what tests/unit/mapper/posegraph_residuals_test.cc checks against central differences, for
// each perturbation convention used here.

#include <Eigen/Core>

#include "mapper/posegraph/pose_graph.h"
#include "mapper/posegraph/se2.h"
#include "shared/core/se3.h"

namespace longmap::posegraph {

// 3D residual. The Jacobians are with respect to the perturbation of shared/vio/pose_manifold.h,
// T = [p + dp, R Exp(dphi)], d = [dp; dphi] (6 x 6 each):
//   J_j = Jr^-1(r) * diag(R_j^T, I)           (Jr^-1: core::RightJacobianInverseSE3, se3.h)
//   J_i = -Jr^-1(r) * Ad(T_j^-1 T_i) * diag(R_i^T, I)
// because [p + dp, R Exp(dphi)] = T * Exp([R^T dp; dphi]) to first order, and
// (T_i Exp(x))^-1 T_j = T_i^-1 T_j * Exp(-Ad((T_i^-1 T_j)^-1) x).
core::Vector6d Residual3d(const core::SE3& T_i, const core::SE3& T_j, const core::SE3& Z_i_j,
                          core::Matrix6d* J_i = nullptr, core::Matrix6d* J_j = nullptr);

// 2D residual over x = [x, y, theta] parameters (plain vectors: the angle is wrapped in r, so
// no manifold is needed). With D = R_z^T R_i^T and dR^T/dtheta = [-s c; -c -s]:
//   J_i = [-D, R_z^T dR_i^T/dtheta_i (t_j - t_i); 0 0 -1],  J_j = [D, 0; 0 0 1].
Eigen::Vector3d Residual2d(const Eigen::Vector3d& x_i, const Eigen::Vector3d& x_j,
                           const Pose2& Z_i_j, Eigen::Matrix3d* J_i = nullptr,
                           Eigen::Matrix3d* J_j = nullptr);

// r of `edge` at the graph's current poses, 6 entries in 3D, 3 in 2D.
Eigen::VectorXd EdgeResidual(const PoseGraph& graph, const PoseGraphEdge& edge);
// 0.5 r^T Omega r of one edge (2D: Omega's planar block), ignoring switches and robust kernels.
double EdgeCost(const PoseGraph& graph, const PoseGraphEdge& edge);
// 0.5 sum_edges r^T Omega r: the cost that `longmap posegraph` reports.
double PoseGraphCost(const PoseGraph& graph);

// U with U^T U = Omega (Omega PSD), so that 0.5 |U r|^2 = 0.5 r^T Omega r: from the eigen
// decomposition Omega = V L V^T, U = sqrt(L) V^T, which also handles a singular Omega.
Eigen::MatrixXd SquareRootInformation(const Eigen::MatrixXd& information);

}  // namespace longmap::posegraph
