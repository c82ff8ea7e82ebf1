#pragma once

// Counts of a map, maplab's "ms" (map_stats): missions, vertices, landmarks by quality,
// observations, edges by type, per mission.

#include <cstdint>
#include <string>
#include <vector>

#include "shared/map/map.h"

namespace longmap::map {

struct MissionStatistics {
  MissionId id;
  std::string name;
  bool base_frame_known = false;
  int64_t vertices = 0;
  int64_t landmarks = 0;  // landmarks whose position is in this mission's frame
  double duration_s = 0.0;
  double distance_m = 0.0;  // summed translation between consecutive vertices
};

struct MapStatistics {
  int64_t missions = 0;
  int64_t vertices = 0;
  int64_t landmarks = 0;
  int64_t good_landmarks = 0;
  int64_t bad_landmarks = 0;
  int64_t unknown_landmarks = 0;
  int64_t observations = 0;
  int64_t keypoints = 0;
  int64_t imu_edges = 0;
  int64_t relative_pose_edges = 0;
  int64_t loop_closure_edges = 0;
  std::vector<MissionStatistics> per_mission;  // in mission order
};

MapStatistics ComputeStatistics(const Map& map);

}  // namespace longmap::map
