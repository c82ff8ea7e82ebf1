#pragma once

// `longmap relax` (maplab's `relax`): loop-closure detection (loop_detection.h), then a robust
// pose-graph optimization (mapper/posegraph) over the map's relative-pose edges (or, where a link
// has only an IMU edge, the VIO's relative pose, map_pose_graph.h) and the loop edges with
// switchable constraints (Sunderhauf & Protzel 2012), and the poses written back.
//
// Landmarks follow their vertices: each landmark moves rigidly with the correction of its first
// observer in its own mission (the earliest such vertex in time),
//   p_M' = T_M_I'(v) * T_M_I(v)^-1 * p_M,
// so it keeps its position relative to the vertex it was first triangulated from (no
// retriangulation: the build pipeline retriangulates after merging, where several missions' rays
// meet). Landmarks without an observer in their own mission stay where they are.

#include <cstdint>
#include <unordered_map>

#include "mapper/loop_closure/loop_detection.h"
#include "mapper/posegraph/map_pose_graph.h"
#include "mapper/posegraph/optimizer.h"
#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::loop_closure {

struct RelaxationOptions {
  LoopDetectionOptions detection;
  posegraph::MapPoseGraphOptions graph;
  posegraph::PoseGraphOptimizerOptions optimizer = [] {
    posegraph::PoseGraphOptimizerOptions o;
    o.robust = posegraph::RobustKernel::kSwitchable;
    return o;
  }();
  // maplab deletes its loop edges after relaxing; we keep them (they are the evidence that joined
  // the missions, and keyframing keeps their vertices), unless told otherwise.
  bool keep_loop_closure_edges = true;

  core::Status Validate() const;
};

struct RelaxationReport {
  LoopDetectionResult detection;
  int loop_edges_added = 0;
  int loop_edges_total = 0;  // loop-closure edges in the optimized graph
  bool optimized = false;    // false when the graph has no loop edge (nothing to relax)
  posegraph::PoseGraphSolveSummary solve;
  double max_vertex_correction_m = 0.0;  // largest change of a vertex position in G
  int64_t landmarks_moved = 0;
};

// Detects loops, adds their edges (ids from `ids`), optimizes, writes poses and landmark positions
// back. Fails (map unchanged) on invalid options, a failed detection or an invalid graph.
core::Expected<RelaxationReport> RelaxMap(map::Map* map, const RelaxationOptions& options,
                                          map::IdGenerator* ids,
                                          const loc::DescriptorProjection* projection = nullptr,
                                          core::ProgressReporter* progress = nullptr);

// Moves every landmark with its first own-mission observer from `T_M_I_before` to the map's
// current pose (see the header). Returns the number of landmarks moved.
int64_t MoveLandmarksWithVertices(const std::unordered_map<map::VertexId, core::SE3>& T_M_I_before,
                                  map::Map* map);

}  // namespace longmap::loop_closure
