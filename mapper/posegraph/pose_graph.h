#pragma once

// A pose graph independent of map::Map: vertices with poses T_W_V in one world frame W, and
// relative-pose edges with information matrices, some flagged as loop closures. Loaded from g2o
// files (g2o_io.h), built from a map::Map (map_pose_graph.h), or synthesized
// (mapper/synthetic/synthetic_pose_graph.h); initialized by initialization.h and optimized by
// optimizer.h. The residual and the cost that the information matrices weigh are defined in
// residuals.h.
//
// 2D graphs keep their poses as planar SE3 (z = 0, rotation about z) and their 3x3 information in
// rows/columns {0, 1, 5} of the 6x6 one (se2.h), so that the readers, writers, the map conversion
// and the evaluation share one representation.

#include <cstdint>
#include <map>
#include <vector>

#include "shared/core/se3.h"
#include "shared/core/status.h"

namespace longmap::posegraph {

enum class GraphDimension { k2d, k3d };
// "2d", "3d".
const char* GraphDimensionName(GraphDimension dimension);

struct PoseGraphVertex {
  core::SE3 T_W_V;
  // False for a vertex known only from the edges that use it (a g2o file without VERTEX lines):
  // its pose is meaningless until an initialization sets it.
  bool has_pose = false;
  // Held constant by the optimizer (g2o FIX lines; the gauge).
  bool fixed = false;
};

// The variance of a loop edge's switch prior 0.5 (prior - s)^2 / variance (factors.h). For a loop
// alone, the s minimizing 0.5 s^2 chi2 + 0.5 (1 - s)^2 / variance is s = 1 / (1 + variance chi2),
// chi2 = r^T Omega r, dimensionless: 0.01 keeps a loop that agrees to its noise (chi2 ~ its 3 or
// 6 dof, s ~ 0.95) and switches off (s < 0.5) one with chi2 > 100. Sunderhauf & Protzel's Xi = 1
// would halve the weight of every loop with chi2 > 1: on the synthetic graphs it switched off
// 156 of 168 true loops (2D) and the ATE grew 8x; 1e-4 is too stiff to let false loops go
// (ATE x2.8). maplab's 1e-8 goes with its loop information of 1e7.
inline constexpr double kDefaultSwitchVariance = 0.01;

struct PoseGraphEdge {
  int64_t from = 0;
  int64_t to = 0;
  // The measured T_from_to (T_i_j: maps points of vertex j into vertex i).
  core::SE3 T_from_to;
  // Information over the residual of residuals.h, in its [rho (m); phi (rad)] order; symmetric
  // positive semi-definite. 2D: the 3x3 [x, y, theta] block embedded as se2.h says.
  core::Matrix6d information = core::Matrix6d::Identity();
  // Loop closures are what a robust kernel may down-weight; odometry edges are always trusted.
  bool is_loop = false;
  double switch_prior = 1.0;
  double switch_variance = kDefaultSwitchVariance;
  // The switch variable s in [0, 1] after a switchable-constraints solve (1 otherwise).
  double switch_value = 1.0;
};

struct PoseGraph {
  GraphDimension dimension = GraphDimension::k3d;
  std::map<int64_t, PoseGraphVertex> vertices;  // by id, ascending: "consecutive" has a meaning
  std::vector<PoseGraphEdge> edges;

  size_t NumLoopEdges() const;
  // Pose of vertex `id` (LONGMAP_CHECKs that it exists).
  const core::SE3& Pose(int64_t id) const;
};

// Every edge joins two distinct existing vertices and has a finite, symmetric, positive
// semi-definite information matrix; a 2D graph's poses and measurements are planar and its
// information has no entries outside the planar block. The message names the edge by its index
// and vertex ids.
core::Status ValidatePoseGraph(const PoseGraph& graph);

// The vertices the optimizer holds constant: the fixed ones, plus the smallest id of every
// connected component that has none. Relative measurements leave each component free up to one
// rigid motion (6 DoF, 3 in 2D); fixing one pose per component removes exactly that. Ascending.
std::vector<int64_t> GaugeVertices(const PoseGraph& graph);

}  // namespace longmap::posegraph
