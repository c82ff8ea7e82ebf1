#include "shared/map/statistics.h"

#include <unordered_map>

namespace longmap::map {

MapStatistics ComputeStatistics(const Map& map) {
  MapStatistics s;
  s.missions = static_cast<int64_t>(map.num_missions());
  s.vertices = static_cast<int64_t>(map.num_vertices());
  s.landmarks = static_cast<int64_t>(map.num_landmarks());
  s.observations = static_cast<int64_t>(map.num_observations());
  std::unordered_map<MissionId, int64_t> landmarks_per_mission;
  for (const auto& [id, l] : map.landmarks()) {
    ++landmarks_per_mission[l.mission_id];
    switch (l.quality) {
      case LandmarkQuality::kGood: ++s.good_landmarks; break;
      case LandmarkQuality::kBad: ++s.bad_landmarks; break;
      case LandmarkQuality::kUnknown: ++s.unknown_landmarks; break;
    }
  }
  for (const auto& [id, v] : map.vertices()) {
    for (const VisualFrame& f : v.frames) s.keypoints += static_cast<int64_t>(f.size());
  }
  for (const auto& [id, e] : map.edges()) {
    switch (e.type()) {
      case EdgeType::kImu: ++s.imu_edges; break;
      case EdgeType::kRelativePose: ++s.relative_pose_edges; break;
      case EdgeType::kLoopClosure: ++s.loop_closure_edges; break;
    }
  }
  for (const MissionId& id : map.mission_ids()) {
    const Mission& m = map.mission(id);
    MissionStatistics ms;
    ms.id = id;
    ms.name = m.name;
    ms.base_frame_known = m.base_frame_known;
    const std::vector<VertexId>& order = map.MissionVertices(id);
    ms.vertices = static_cast<int64_t>(order.size());
    ms.landmarks = landmarks_per_mission[id];
    if (!order.empty()) {
      ms.duration_s = core::NsToSeconds(map.vertex(order.back()).t_ns - map.vertex(order.front()).t_ns);
    }
    for (size_t i = 1; i < order.size(); ++i) {
      ms.distance_m += core::TranslationDistance(map.vertex(order[i - 1]).T_M_I, map.vertex(order[i]).T_M_I);
    }
    s.per_mission.push_back(ms);
  }
  return s;
}

}  // namespace longmap::map
