#pragma once

// Rigid alignment of missions (maplab's anchoring, `aam`): every mission's base frame T_G_M is
// found from the missions whose base frame is already known.
//
// One pair (A known, B not): a place database of A's good landmarks (positions in G), and every
// `vertex_stride`-th vertex of B localized against it, each camera on its own, with the keypoints
// and descriptors B's frames already hold. A success of camera C of vertex v gives
//   T_G_MB = T_G_C * (T_MB_I(v) * T_I_C)^-1 = T_G_C * T_C_MB,
// with covariance Ad(T_MB_C) Sigma_C Ad(T_MB_C)^T (T_G_C Exp(xi) T_C_MB = T_G_MB Exp(Ad(T_MB_C) xi)).
// A RANSAC over those estimates (transform_ransac.h) picks the consistent ones and refines.
//
// Anchoring: breadth first. The missions with a known base frame start the queue; each mission
// taken from the queue is the database for every mission still unknown, and a mission aligned
// through it joins the queue. So a mission that overlaps only one other still anchors, through
// that one; missions that overlap nothing stay unknown and are reported. When no base frame is
// known, maplab's `sbk` would make the first mission the reference; here every mission not yet
// reached roots its own search, and the largest group of mutually aligned missions defines G
// (ties: the one with the earlier root, so with full overlap it is the first mission, as maplab),
// its root keeping its T_G_M. Missions of the other groups are reset to unknown.

#include <string>
#include <vector>

#include "mapper/alignment/transform_ransac.h"
#include "mapper/loop_closure/place_database.h"
#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/map/map.h"

namespace longmap::alignment {

struct MissionAlignmentOptions {
  loop_closure::PlaceDatabaseOptions database;
  loop_closure::PlaceQueryOptions query;
  TransformRansacOptions ransac;
  int vertex_stride = 1;  // query every n-th vertex of the mission being aligned
  // A pair is accepted with at least this many localized frames (besides the RANSAC's gates):
  // with fewer, one look-alike place could decide a mission's frame.
  int min_localized_frames = 3;

  core::Status Validate() const;
};

// The result of aligning one mission against one database mission.
struct PairAlignment {
  map::MissionId database_mission;
  map::MissionId query_mission;
  int queried_frames = 0;    // camera frames localized against the database
  int localized_frames = 0;  // of which successful (the per-frame estimates)
  // The others, by the stage that rejected them (loc::LocalizationStatus).
  int no_matches = 0;
  int covisibility_rejected = 0;
  int pose_rejected = 0;
  int ransac_inliers = 0;
  double inlier_ratio = 0.0;  // of the RANSAC, over the localized frames
  bool accepted = false;
  core::SE3 T_G_M;  // of the query mission (meaningful when accepted)
  core::Matrix6d T_G_M_covariance = core::Matrix6d::Zero();
};

// Localizes `query_mission` against `database` (built from known missions) and estimates its T_G_M.
// Fails on invalid options.
core::Expected<PairAlignment> AlignMissionToDatabase(const map::Map& map,
                                                     const loop_closure::PlaceDatabase& database,
                                                     const map::MissionId& database_mission,
                                                     const map::MissionId& query_mission,
                                                     const MissionAlignmentOptions& options);

struct MissionAlignmentReport {
  std::vector<map::MissionId> known_before;  // base frame known on entry, or the chosen reference
  std::vector<map::MissionId> aligned;       // anchored by this call, in anchoring order
  std::vector<map::MissionId> unaligned;     // overlap nothing anchored: still unknown
  std::vector<PairAlignment> pairs;          // every pair tried, in order
};

// Anchors every mission it can; sets Mission::T_G_M, base_frame_known and T_G_M_covariance.
// `projection` may be null: then one is learned from the map's tracks. Fails (map unchanged) on
// invalid options; a mission that cannot be aligned is an outcome, not an error.
// `progress`, if given, counts queried camera frames.
core::Expected<MissionAlignmentReport> AlignMissions(map::Map* map,
                                                     const MissionAlignmentOptions& options,
                                                     const loc::DescriptorProjection* projection = nullptr,
                                                     core::ProgressReporter* progress = nullptr);

}  // namespace longmap::alignment
