#pragma once

// Loop-closure detection inside and across missions with the place-recognition engine
// (place_database.h): one database over every anchored mission, and each vertex's cameras queried
// against it with the query's own temporal neighbourhood excluded (database keyframes of the same
// mission less than min_time_separation_s away: maplab's lc_min_image_time_seconds = 10 s).
//
// A localized query q (camera C, result T_G_C with covariance Sigma_C) gives
//  - landmark matches: for every inlier (query keypoint k, database landmark l) where k observes
//    a landmark other than l, the pair (landmark of k, l) is the same 3D point seen twice:
//    the input of landmark merging;
//  - a loop-closure edge, if it passes maplab's stricter edge gates (lc_edge_min_inlier_count 20,
//    lc_edge_min_inlier_ratio 0.5): A = the database vertex d that observes most of the inlier
//    landmarks (outside the excluded neighbourhood), B = q, and
//        T_A_B = T_G_I(d)^-1 * T_G_C * T_I_C^-1,
//    whose right-perturbation covariance is Sigma_I = Ad(T_I_C) Sigma_C Ad(T_I_C)^T (T_G_I(d) is
//    taken as exact: the landmarks that fixed T_G_C were estimated together with d), plus a floor
//    (PnP's covariance ignores the landmarks' own errors and is over-confident).
// Two vertices already joined by a loop-closure edge (in the map, or found earlier in this pass,
// in either direction) get no second one; their landmark matches are still collected.

#include <cstdint>
#include <vector>

#include "mapper/loop_closure/place_database.h"
#include "shared/core/progress.h"
#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/map/id.h"
#include "shared/map/map.h"

namespace longmap::loop_closure {

struct LoopDetectionOptions {
  PlaceDatabaseOptions database;
  PlaceQueryOptions query;
  double min_time_separation_s = 10.0;  // s, same-mission keyframes closer than this are excluded
  bool within_missions = true;          // loops of a mission with itself
  bool across_missions = true;          // loops between missions
  int vertex_stride = 1;                // query every n-th vertex
  int edge_min_inliers = 20;            // loop-edge gate (maplab lc_edge_min_inlier_count)
  double edge_min_inlier_ratio = 0.5;   // loop-edge gate (maplab lc_edge_min_inlier_ratio)
  double edge_floor_translation_sigma_m = 0.02;  // covariance floor of a loop edge, m per axis
  double edge_floor_rotation_sigma_deg = 0.2;    // covariance floor of a loop edge, deg per axis
  // Prior variance of each edge's switch variable (edge.h): s settles near 1 / (1 + v chi2) for a
  // loop whose whitened squared error chi2 the rest of the graph cannot remove, so v = 0.01
  // halves the weight of a loop ~10 sigma off and switches off the grossly wrong ones.
  double switch_variance = 0.01;

  core::Status Validate() const;
};

// A detected loop: from = the database vertex A, to = the query vertex B.
struct LoopCandidate {
  map::VertexId from;
  map::VertexId to;
  core::SE3 T_A_B;
  core::Matrix6d covariance = core::Matrix6d::Identity();
  int inliers = 0;
  double inlier_ratio = 0.0;
};

// The same 3D point seen as two landmarks: `query` (observed by the query keypoint) and `matched`.
struct LandmarkMatch {
  map::LandmarkId query;
  map::LandmarkId matched;
  friend bool operator==(const LandmarkMatch&, const LandmarkMatch&) = default;
};

struct LoopDetectionResult {
  int queried_frames = 0;
  int localized_frames = 0;
  std::vector<LoopCandidate> loops;             // passed the edge gates, one per vertex pair
  std::vector<LandmarkMatch> landmark_matches;  // unique pairs, in detection order
};

// Reads the map only. Missions without a known base frame are left out (except in a one-mission
// map). `projection` may be null: then one is learned from the map's tracks. Fails on invalid
// options or when the map has no usable landmark. `progress` counts queried camera frames.
core::Expected<LoopDetectionResult> DetectLoopClosures(const map::Map& map,
                                                       const LoopDetectionOptions& options,
                                                       const loc::DescriptorProjection* projection = nullptr,
                                                       core::ProgressReporter* progress = nullptr);

// Adds one LoopClosureEdge per candidate (ids from `ids`, switch variable 1, the options' switch
// variance). Returns the new edges' ids; on error none is left in the map.
core::Expected<std::vector<map::EdgeId>> AddLoopClosureEdges(const LoopDetectionResult& detection,
                                        const LoopDetectionOptions& options, map::IdGenerator* ids,
                                        map::Map* map);

}  // namespace longmap::loop_closure
