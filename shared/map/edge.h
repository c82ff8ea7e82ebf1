#pragma once

// Edges of the pose graph. IMU and relative-pose (odometry) edges join consecutive vertices of one
// mission (from = earlier); loop-closure edges join any two vertices, possibly of different missions.

#include <variant>
#include <vector>

#include "shared/core/se3.h"
#include "shared/map/id.h"
#include "shared/sensors/imu.h"

namespace longmap::map {

enum class EdgeType { kImu = 0, kRelativePose = 1, kLoopClosure = 2 };
// "imu", "relative_pose", "loop_closure".
const char* EdgeTypeName(EdgeType type);

// The raw IMU samples between the two vertices, strictly increasing in time and inside
// [from.t_ns, to.t_ns]. Consecutive edges may share the boundary sample.
struct ImuEdge {
  std::vector<sensors::ImuSample> samples;
};

// A measured T_A_B, A = the from vertex's I, B = the to vertex's I. Covariance in the tangent space
// of the right perturbation T_A_B = T_hat * Exp(xi), xi = [rho (m); phi (rad)].
struct RelativePoseEdge {
  core::SE3 T_A_B;
  core::Matrix6d covariance = core::Matrix6d::Identity();
};

// A loop closure T_A_B with a switchable constraint (Sunderhauf & Protzel 2012): the optimizer
// scales the residual by the switch variable s in [0, 1], held near its prior 1 with
// switch_variance (maplab's lc_switch_variable_variance default 1e-8).
struct LoopClosureEdge {
  core::SE3 T_A_B;
  core::Matrix6d covariance = core::Matrix6d::Identity();
  double switch_variable = 1.0;
  double switch_variance = 1e-8;
};

struct Edge {
  EdgeId id;
  VertexId from;
  VertexId to;
  std::variant<ImuEdge, RelativePoseEdge, LoopClosureEdge> data;

  EdgeType type() const { return static_cast<EdgeType>(data.index()); }
};

}  // namespace longmap::map
