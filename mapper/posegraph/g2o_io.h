#pragma once

// g2o text files of 2D and 3D pose graphs (the format of the standard benchmark graphs: M3500,
// Intel, sphere2500, parking-garage, ...). One record per line, '#' starts a comment:
//   VERTEX_SE2 id x y theta
//   EDGE_SE2 i j dx dy dtheta  I11 I12 I13 I22 I23 I33          (upper triangle, row by row)
//   VERTEX_SE3:QUAT id x y z qx qy qz qw
//   EDGE_SE3:QUAT i j x y z qx qy qz qw  I11 I12 .. I16 I22 .. I66  (21 entries, upper triangle)
//   FIX id [id ...]
// A file is all 2D or all 3D. An edge is a loop closure unless it joins consecutive ids
// (|i - j| = 1). Vertices that only edges name get has_pose = false (initialize them).
//
// Information: EDGE_SE2's is over [dx, dy, dtheta], which is our 2D residual: taken as is.
// EDGE_SE3:QUAT's is over g2o's error [t; qx qy qz] of Z^-1 T_i^-1 T_j (the quaternion with
// qw >= 0), already in our [rho; phi] order; to first order t = rho and q_xyz = phi / 2, so with
// S = diag(I3, I3 / 2):  Omega_ours = S Omega_g2o S  (rotation block / 4, cross blocks / 2), which
// makes 0.5 r^T Omega r agree with g2o's 0.5 chi2 near the optimum. The writer applies the
// inverse, Omega_g2o = S^-1 Omega S^-1; the factors are powers of two, so a round trip is exact.

#include <string>

#include "mapper/posegraph/pose_graph.h"
#include "shared/core/status.h"

namespace longmap::posegraph {

// Errors name "<path>:<line>: <tag> field '<field>': ..." for bad numbers, and the line for bad
// records, unknown tags, duplicate vertices, mixed 2D/3D, and invalid information matrices.
core::Expected<PoseGraph> ReadG2o(const std::string& path);
// The same from text; `name` stands for the path in messages.
core::Expected<PoseGraph> ParseG2o(const std::string& text, const std::string& name);

// Writes every vertex that has a pose, every edge, and one FIX line listing the fixed vertices,
// atomically; numbers in the shortest form that reads back to the same double.
core::Status WriteG2o(const PoseGraph& graph, const std::string& path);
std::string FormatG2o(const PoseGraph& graph);

// S Omega_g2o S and back (see above).
core::Matrix6d InformationFromG2oSe3(const core::Matrix6d& information_g2o);
core::Matrix6d InformationToG2oSe3(const core::Matrix6d& information);

}  // namespace longmap::posegraph
