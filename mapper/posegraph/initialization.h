#pragma once

// Initial poses for a pose graph, before the local (Gauss-Newton / LM) solve, which only finds the
// minimum of the basin it starts in:
//   kFile      the poses the graph came with (every vertex must have one).
//   kOdometry  compose the measurements of the odometry (non-loop) edges outward from the gauge
//              vertices: T_j = T_i Z_i_j. For a g2o file of consecutive ids this is the classic
//              "chain the odometry"; rotation drift accumulates along the chain.
//   kChordal   Carlone et al. 2015 ("Initialization techniques for 3D SLAM: a survey on rotation
//              estimation and its use in pose graph optimization"), chordal relaxation: over all
//              edges, loops included,
//                min_R sum w_ij |R_i Z_R_ij - R_j|_F^2     (linear least squares on the 9 (2D: 4)
//                                                           entries, R_i unconstrained matrices)
//              then each R_i projected to the nearest rotation (SVD; 2D: normalize [cos, sin]),
//              then, with R_i fixed, the translations by linear least squares:
//                min_t sum (t_j - t_i - R_i t_ij)^T W_ij (t_j - t_i - R_i t_ij),
//                W_ij = (R_i R_z) Omega_tt (R_i R_z)^T  (the translation information in W),
//              w_ij = trace(Omega_phiphi) / 3 (2D: Omega_thetatheta). Loops spread the drift
//              over the whole graph instead of leaving it at the end of a chain, which is what
//              gets a local solver into the global optimum's basin on graphs with large rotation
//              drift. Outlier loops are averaged in too: with false loops prefer kOdometry.
// Gauge vertices (pose_graph.h) keep their pose (identity if they have none); fixed vertices keep
// theirs in kOdometry too.

#include <string>

#include "mapper/posegraph/pose_graph.h"
#include "shared/core/status.h"

namespace longmap::posegraph {

enum class InitMethod { kFile, kOdometry, kChordal };
// "file", "odometry", "chordal".
const char* InitMethodName(InitMethod method);
core::Expected<InitMethod> InitMethodFromName(const std::string& name);

// Sets every vertex's pose (has_pose = true). Fails, leaving the graph unchanged, on an invalid
// graph, a vertex without a pose (kFile), a vertex no odometry path reaches (kOdometry), or
// singular normal equations (kChordal).
core::Status InitializePoseGraph(InitMethod method, PoseGraph* graph);

core::Status InitializeFromOdometry(PoseGraph* graph);
core::Status InitializeChordal(PoseGraph* graph);

}  // namespace longmap::posegraph
