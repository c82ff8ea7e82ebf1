#pragma once

// What the map commands share: loading and saving with progress on stderr, and the statistics
// JSON of `stats` (also the "after" summary of the commands that change a map).

#include <string>

#include <nlohmann/json.hpp>

#include "shared/core/status.h"
#include "shared/map/map.h"
#include "shared/map/statistics.h"

namespace longmap::cli {

// LoadMap / SaveMap with a progress line counting vertices.
core::Expected<map::Map> LoadMapWithProgress(const std::string& path);
core::Status SaveMapWithProgress(const map::Map& map, const std::string& path);

// {"missions", "vertices", "landmarks", "good_landmarks", "bad_landmarks", "unknown_landmarks",
//  "observations", "keypoints", "edges": {"imu", "relative_pose", "loop_closure"},
//  "per_mission": [{"id", "name", "base_frame_known", "vertices", "landmarks", "duration_s",
//  "distance_m"}]}
nlohmann::json StatisticsJson(const map::MapStatistics& s);

}  // namespace longmap::cli
