#pragma once

// Keyframing with maplab's heuristic (map-sparsification/keyframe-pruning.cc): walk each mission
// in time order and keep a vertex as a keyframe when, tested in this order,
//   1. kf_every_nth consecutive vertices have been dropped since the last keyframe, or
//   2. it shares fewer than kf_min_shared_landmarks landmarks with the last keyframe, or
//   3. it is at least kf_distance_m from the last keyframe, or
//   4. it is rotated at least kf_rotation_deg from the last keyframe;
// plus (maplab 2.0) vertices with a loop-closure edge. The first and the last vertex are always
// kept. Every other vertex is merged into the keyframe before it:
//  - IMU edges along the dropped run are concatenated into one edge (no sample lost);
//  - relative-pose edges are composed, T_A_C = T_A_B * T_B_C, with the covariance propagated to
//    first order, Cov_AC = Ad(T_BC^-1) Cov_AB Ad(T_BC^-1)^T + Cov_BC (right perturbations);
//    if a link of the run has no relative-pose edge, the run gets none (as in maplab);
//  - landmarks stay where they are: they are stored in the mission frame, not in a vertex, so a
//    vertex's removal never moves or deletes one;
//  - the keypoints of a dropped vertex are measurements taken from the dropped pose and cannot
//    be re-attached to another pose without becoming wrong, so, as in maplab's
//    mergeNeighboringVertices, they leave with their vertex; their count is reported.
// The ground-truth pose is not read (vertex.h).

#include <cstdint>
#include <vector>

#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::mapper {

struct KeyframingOptions {
  double kf_distance_m = 0.75;         // m, translation to the last keyframe
  double kf_rotation_deg = 20.0;       // deg, rotation angle to the last keyframe
  int kf_every_nth = 10;               // consecutive dropped vertices that force a keyframe
  int kf_min_shared_landmarks = 20;    // landmarks co-observed with the last keyframe
  bool keep_loop_closure_vertices = true;  // maplab 2.0: a vertex with an LC edge is a keyframe

  core::Status Validate() const;
};

// Why a vertex was kept.
enum class KeyframeReason { kFirst, kEveryNth, kFewSharedLandmarks, kDistance, kRotation, kLoopClosure, kLast };
const char* KeyframeReasonName(KeyframeReason reason);

struct Keyframe {
  map::VertexId id;
  KeyframeReason reason;
};

// The keyframes of one mission, in time order (reads the map only).
std::vector<Keyframe> SelectKeyframes(const map::Map& map, const map::MissionId& mission,
                                      const KeyframingOptions& options);

struct KeyframingResult {
  int64_t vertices_before = 0;
  int64_t vertices_after = 0;
  int64_t observations_removed = 0;  // keypoint observations of the dropped vertices
  int64_t imu_edges_merged = 0;      // IMU edges replaced by concatenations
  int64_t relative_pose_edges_merged = 0;
  int64_t relative_pose_edges_dropped = 0;  // from runs with a missing relative-pose link
  int64_t loop_closure_edges_removed = 0;   // only with keep_loop_closure_vertices = false
};

// Selects keyframes in every mission and merges the rest away. `progress` counts vertices.
core::Expected<KeyframingResult> KeyframeMap(map::Map* map, const KeyframingOptions& options,
                                             core::ProgressReporter* progress = nullptr);

}  // namespace longmap::mapper
