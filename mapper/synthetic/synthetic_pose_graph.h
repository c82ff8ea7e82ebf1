#pragma once

// Synthetic pose graphs with known truth, the shape of the standard benchmarks:
//   2D  a Manhattan-world walk on a square grid (Olson's M3500): one step per vertex along the
//       heading, turning left or right at random; a vertex that comes back to a grid node visited
//       before gets a loop closure to one of those earlier visits.
//   3D  a sphere (sphere2500): a spiral from the south to the north pole with `vertices_per_ring`
//       vertices per turn, x along the motion and z along the outward normal; vertex k closes a
//       loop to vertex k - vertices_per_ring, the one a turn below.
// Odometry and loop measurements are the true relative poses with noise in the residual's tangent
// space (3D: Z = T_i^-1 T_j * Exp(n); 2D: Z = (T_i^-1 T_j) * Pose2(n)), n ~ N(0, diag(sigma^2)),
// and information diag(1 / sigma^2), so the truth is a sample the cost model describes exactly.
// False loops join random vertex pairs with a random relative pose (Sunderhauf & Protzel's random
// outliers) and the same information as true loops.
// Initial poses are the noisy odometry chained from the true first pose, as in a g2o dataset file.

#include <cstdint>
#include <vector>

#include "mapper/posegraph/pose_graph.h"
#include "shared/core/se3.h"
#include "shared/core/status.h"

namespace longmap::synthetic {

struct SyntheticPoseGraphOptions {
  posegraph::GraphDimension dimension = posegraph::GraphDimension::k3d;
  int num_vertices = 500;  // at least 10
  double step_m = 1.0;     // distance between consecutive vertices, m (2D: the grid cell)
  // 2D: chance of turning at each step, and the grid's side in cells (0: sqrt(num_vertices) / 2).
  double turn_probability = 0.3;
  int grid_cells = 0;
  // 3D: vertices per turn of the spiral (0: sqrt(num_vertices)).
  int vertices_per_ring = 0;
  // Chance that a true loop candidate becomes an edge.
  double loop_probability = 1.0;
  // Measurement noise of odometry and loop edges: per axis, m and rad.
  double translation_sigma_m = 0.02;
  double rotation_sigma_rad = 0.005;
  // False loops added, as a fraction of the number of true loops (0.2: one false per five true).
  double false_loop_fraction = 0.0;
  // Half-width (m) of the uniform translation of a false loop's measurement.
  double false_loop_translation_m = 10.0;
  uint64_t seed = 1;

  core::Status Validate() const;
};

struct SyntheticPoseGraph {
  posegraph::PoseGraph graph;
  std::vector<core::SE3> truth;     // T_W_V by vertex id (ids are 0..n-1)
  std::vector<bool> is_false_loop;  // by edge index
  size_t true_loops = 0;
  size_t false_loops = 0;
};

core::Expected<SyntheticPoseGraph> MakeSyntheticPoseGraph(const SyntheticPoseGraphOptions& options);

}  // namespace longmap::synthetic
