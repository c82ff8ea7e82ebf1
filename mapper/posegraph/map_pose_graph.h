#pragma once

// The pose graph of a map::Map, for `longmap relax`: vertices are the map's vertices at T_G_I
// (each mission through its T_G_M), edges its relative-pose (odometry) and loop-closure edges
// with information = covariance^-1 (both are stated in the right-perturbation tangent space
// [rho; phi] that residuals.h's r lives in, so no conversion is needed). After OptimizePoseGraph,
// ApplyPoseGraphToMap writes the poses back as T_M_I = T_G_M^-1 T_G_I (the missions' base frames
// stay as they are) and the loop edges' switch values into LoopClosureEdge::switch_variable.
//
// Graph vertex k is vertex_ids[k]: missions in map order, each mission's vertices in time order,
// so a mission's odometry chain has consecutive ids. IMU edges carry no relative pose; with
// odometry_from_imu_edges, consecutive vertices joined only by an IMU edge get an odometry edge
// with their current relative pose and the covariance below, which keeps the VIO's local shape
// while loops correct the drift (a stand-in for IMU terms until relax has them).

#include <vector>

#include "mapper/posegraph/pose_graph.h"
#include "shared/core/status.h"
#include "shared/map/id.h"
#include "shared/map/map.h"

namespace longmap::posegraph {

struct MapPoseGraphOptions {
  bool odometry_from_imu_edges = true;
  // Standard deviations of the odometry edges made from IMU edges, per edge: m and rad.
  double imu_odometry_translation_sigma_m = 0.05;
  double imu_odometry_rotation_sigma_rad = 0.01;

  core::Status Validate() const;
};

struct MapPoseGraph {
  PoseGraph graph;                        // 3D
  std::vector<map::VertexId> vertex_ids;  // by graph vertex id
  std::vector<map::EdgeId> edge_ids;      // by graph edge index; invalid for IMU-derived edges
};

// Fails on a relative-pose or loop-closure covariance that is not symmetric positive definite
// (the message names the edge id).
core::Expected<MapPoseGraph> BuildMapPoseGraph(const map::Map& map,
                                               const MapPoseGraphOptions& options);

// Writes poses and switch values back. Fails, changing nothing, if `built` does not match `map`
// (a vertex or edge that no longer exists, an edge of another type).
core::Status ApplyPoseGraphToMap(const MapPoseGraph& built, map::Map* map);

}  // namespace longmap::posegraph
