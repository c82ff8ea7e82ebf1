#pragma once

// Keyframing with maplab's heuristic (map-sparsification/keyframe-pruning.cc): walk each mission
// in time order and keep a vertex as a keyframe when, tested in this order,
//   1. kf_every_nth consecutive vertices have been dropped since the last keyframe, or
//   2. it shares fewer than kf_min_shared_landmarks landmarks with the last keyframe, or
//   3. it is at least kf_distance_m from the last keyframe, or
//   4. it is rotated at least kf_rotation_deg from the last keyframe;
// plus (maplab 2.0) vertices with a loop-closure edge. The first and the last vertex are always
// kept.
//
// What "keeps every observation" means here. A keypoint is a measurement taken from its vertex's
// pose; re-attaching it to another pose would make it a wrong measurement, so an observation can
// only be kept by keeping its vertex. What a robot needs from the map is the landmarks' support:
// a landmark that had enough observations to be usable (landmark quality's min_observers, 4)
// must not lose it to keyframing. So, on top of maplab's rules:
//   5. landmark support: every landmark not marked bad with at least
//      kf_min_landmark_observations observations keeps at least that many. Where the rules above
//      would leave some fewer, the fewest dropped vertices that make up the shortfall become
//      keyframes (reason kLandmarkSupport): greedy set cover, each time the vertex adding the
//      most missing observations, ties to the one farthest in time from the kept vertices of its
//      mission (the widest baseline). On a 60 s, 20 Hz ingested stereo session (1183 vertices,
//      13509 good landmarks) maplab's rules keep 113 vertices and 8730 landmarks stay good after
//      re-evaluation; with this rule 371 vertices and 12024 good. Protecting bad landmarks too
//      (their observers are mostly runs of consecutive frames) kept 1134 of the 1183.
//      This pass only adds keyframes; the rule pass is maplab's, unchanged.
// Then every observation of a kept vertex is kept untouched; the observations of dropped
// vertices leave with them (counted); a landmark left with no observation at all (only possible
// for one that had fewer than kf_min_landmark_observations) is removed and counted, as maplab's
// mergeNeighboringVertices removes orphaned landmarks. kf_min_landmark_observations = 0 gives
// maplab's behaviour exactly.
//
// Every dropped vertex is merged into the keyframe before it:
//  - IMU edges along the dropped run are concatenated into one edge (no sample lost);
//  - relative-pose edges are composed, T_A_C = T_A_B * T_B_C, with the covariance propagated to
//    first order, Cov_AC = Ad(T_BC^-1) Cov_AB Ad(T_BC^-1)^T + Cov_BC (right perturbations);
//    if a link of the run has no relative-pose edge, the run gets none (as in maplab);
//  - landmarks stay where they are: they are stored in the mission frame, not in a vertex, so a
//    vertex's removal never moves one.
// The ground-truth pose is not read (vertex.h).

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::keyframing {

struct KeyframingOptions {
  double kf_distance_m = 0.75;         // m, translation to the last keyframe
  double kf_rotation_deg = 20.0;       // deg, rotation angle to the last keyframe
  int kf_every_nth = 10;               // consecutive dropped vertices that force a keyframe
  int kf_min_shared_landmarks = 20;    // landmarks co-observed with the last keyframe
  bool keep_loop_closure_vertices = true;  // maplab 2.0: a vertex with an LC edge is a keyframe
  // Observations (backlinks, as landmark quality counts them) a landmark not marked bad that has
  // at least this many keeps; 0 turns the landmark-support rule off. Keep it equal to the
  // landmark-quality min_observers, so that keyframing never turns a landmark bad by count.
  int kf_min_landmark_observations = 4;

  core::Status Validate() const;
};

// Why a vertex was kept.
enum class KeyframeReason {
  kFirst, kEveryNth, kFewSharedLandmarks, kDistance, kRotation, kLoopClosure, kLast, kLandmarkSupport
};
const char* KeyframeReasonName(KeyframeReason reason);

struct Keyframe {
  map::VertexId id;
  KeyframeReason reason;
};

// Rules 1-4, loop closures, first and last, on one mission: maplab's selection (reads the map).
std::vector<Keyframe> SelectKeyframesByRules(const map::Map& map, const map::MissionId& mission,
                                             const KeyframingOptions& options);
// The full selection (rules, then landmark support) of every mission, each in time order. The
// support rule looks across missions: a landmark's observations from any mission count.
std::unordered_map<map::MissionId, std::vector<Keyframe>> SelectAllKeyframes(const map::Map& map,
                                                                             const KeyframingOptions& options);
// SelectAllKeyframes(map, options)[mission].
std::vector<Keyframe> SelectKeyframes(const map::Map& map, const map::MissionId& mission,
                                      const KeyframingOptions& options);

struct KeyframingResult {
  int64_t vertices_before = 0;
  int64_t vertices_after = 0;
  int64_t support_keyframes = 0;     // vertices kept by the landmark-support rule alone
  int64_t observations_before = 0;
  int64_t observations_after = 0;    // = before - removed: those of the kept vertices, all of them
  int64_t observations_removed = 0;  // keypoint observations of the dropped vertices
  int64_t landmarks_removed = 0;     // left with no observation (had fewer than the support minimum)
  int64_t imu_edges_merged = 0;      // IMU edges replaced by concatenations
  int64_t relative_pose_edges_merged = 0;
  int64_t relative_pose_edges_dropped = 0;  // from runs with a missing relative-pose link
  int64_t loop_closure_edges_removed = 0;   // only with keep_loop_closure_vertices = false
};

// Selects keyframes in every mission and merges the rest away. `progress` counts vertices.
core::Expected<KeyframingResult> KeyframeMap(map::Map* map, const KeyframingOptions& options,
                                             core::ProgressReporter* progress = nullptr);

}  // namespace longmap::keyframing
