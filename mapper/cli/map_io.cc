#include "mapper/cli/map_io.h"

#include "shared/core/progress.h"
#include "shared/map/storage.h"

namespace longmap::cli {

core::Expected<map::Map> LoadMapWithProgress(const std::string& path) {
  core::ProgressOptions options;
  options.label = "vertices loaded";
  core::ProgressReporter progress(options);
  core::Expected<map::Map> map = map::LoadMap(path, &progress);
  progress.Finish(map.ok() ? path : "failed");
  return map;
}

core::Status SaveMapWithProgress(const map::Map& map, const std::string& path) {
  core::ProgressOptions options;
  options.label = "vertices saved";
  options.total = static_cast<int64_t>(map.num_vertices());
  core::ProgressReporter progress(options);
  const core::Status status = map::SaveMap(map, path, &progress);
  progress.Finish(status.ok() ? path : "failed");
  return status;
}

nlohmann::json StatisticsJson(const map::MapStatistics& s) {
  nlohmann::json missions = nlohmann::json::array();
  for (const map::MissionStatistics& m : s.per_mission) {
    missions.push_back({{"id", m.id.Hex()},
                        {"name", m.name},
                        {"base_frame_known", m.base_frame_known},
                        {"vertices", m.vertices},
                        {"landmarks", m.landmarks},
                        {"duration_s", m.duration_s},
                        {"distance_m", m.distance_m}});
  }
  return {{"missions", s.missions},
          {"vertices", s.vertices},
          {"landmarks", s.landmarks},
          {"good_landmarks", s.good_landmarks},
          {"bad_landmarks", s.bad_landmarks},
          {"unknown_landmarks", s.unknown_landmarks},
          {"observations", s.observations},
          {"keypoints", s.keypoints},
          {"edges",
           {{"imu", s.imu_edges}, {"relative_pose", s.relative_pose_edges}, {"loop_closure", s.loop_closure_edges}}},
          {"per_mission", missions}};
}

}  // namespace longmap::cli
