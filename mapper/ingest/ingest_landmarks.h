#pragma once

// Landmarks from feature tracks, for `longmap ingest`: every keypoint of a track is one
// observation of the same physical point, so a track becomes one landmark, placed at the VIO's
// vertex poses (which stay fixed here).
//
// Per track:
//   1. linear N-view triangulation of all its observations (TriangulateRays,
//      mapper/triangulation/triangulation.h);
//   2. up to two rounds of: drop the observations whose reprojection error exceeds
//      max_reprojection_error_px (or that see the point behind the camera), re-triangulate the
//      rest. KLT drift and a wrong stereo match show up here; a track that loses more than half
//      its observations is not a point and is rejected whole;
//   3. kept if min_observations observations from min_vertices distinct vertices remain.
// Then all landmarks are refined together with RetriangulateLandmarks (Levenberg-Marquardt on the
// reprojection errors) and the observations the refined point still cannot explain are dropped
// once more; maplab's quality rules (mapper/landmark_quality/landmark_quality.h) mark each landmark good or bad.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "mapper/landmark_quality/landmark_quality.h"
#include "shared/core/status.h"
#include "shared/map/id.h"
#include "shared/map/map.h"

namespace longmap::ingest {

struct TrackLandmarkOptions {
  int min_observations = 2;                // observations a landmark keeps at least (count)
  int min_vertices = 2;                    // distinct observing vertices (count); 1 admits
                                           // landmarks seen by one stereo pair only
  double min_ray_angle_deg = 0.1;          // linear triangulation rejects less parallax (deg)
  double max_reprojection_error_px = 3.0;  // observations beyond this are dropped (px)
  int max_refinement_iterations = 10;      // Levenberg-Marquardt iterations per landmark
  landmark_quality::LandmarkQualityOptions quality;

  core::Status Validate() const;
};

struct TrackLandmarkStats {
  int64_t tracks = 0;                  // candidates (a track split by a reset counts twice)
  int64_t landmarks = 0;               // added to the map
  int64_t rejected_short = 0;          // too few observations or vertices
  int64_t rejected_degenerate = 0;     // rays (near) parallel, or the point behind a camera
  int64_t rejected_inconsistent = 0;   // more than half the observations did not fit
  int64_t observations_dropped = 0;    // by the reprojection test
  int64_t good = 0;                    // quality after the update
  int64_t bad = 0;
  double mean_reprojection_error_px = 0.0;  // over the kept observations, after refinement
};

// Collects the keypoints of each track while the vertices are being made. A track that
// reappears in a new segment (after a VIO reset) starts a new candidate.
class TrackCollector {
 public:
  void Add(int segment, uint64_t track_id, const map::Observation& observation);
  // Candidates in the order their tracks first appeared.
  const std::vector<std::vector<map::Observation>>& tracks() const { return tracks_; }

 private:
  struct Current {
    int segment = 0;
    size_t index = 0;  // into tracks_
  };
  std::unordered_map<uint64_t, Current> current_;
  std::vector<std::vector<map::Observation>> tracks_;
};

// Adds one landmark of `mission_id` per accepted track (ids from `ids`), with its observations.
// The vertices the observations name must exist in `map` with their final poses.
core::Expected<TrackLandmarkStats> AddTrackLandmarks(
    const std::vector<std::vector<map::Observation>>& tracks, const map::MissionId& mission_id,
    const TrackLandmarkOptions& options, map::IdGenerator* ids, map::Map* map);

}  // namespace longmap::ingest
