// longmap stats MAP: counts of a map (maplab's "ms").

#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "mapper/cli/map_io.h"
#include "shared/map/statistics.h"

namespace longmap::cli {

int RunStats(int argc, char** argv) {
  CLI::App app{"Counts of a map: missions, vertices, landmarks by quality, observations, edges by type.",
               "longmap stats"};
  std::string path;
  bool json = false;
  app.add_option("map", path, "map file")->required();
  AddJsonFlag(&app, &json);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  const core::Expected<map::Map> map = LoadMapWithProgress(path);
  if (!map.ok()) return Fail("stats", map.status().ToString());
  const map::MapStatistics s = map::ComputeStatistics(*map);
  std::printf("%s: %ld missions, %ld vertices, %ld landmarks (%ld good, %ld bad, %ld unknown), "
              "%ld observations, %ld keypoints\n",
              path.c_str(), s.missions, s.vertices, s.landmarks, s.good_landmarks, s.bad_landmarks,
              s.unknown_landmarks, s.observations, s.keypoints);
  std::printf("edges: %ld imu, %ld relative_pose, %ld loop_closure\n", s.imu_edges, s.relative_pose_edges,
              s.loop_closure_edges);
  for (const map::MissionStatistics& m : s.per_mission) {
    std::printf("mission %s '%s': %ld vertices, %ld landmarks, %.1f s, %.1f m, base frame %s\n",
                m.id.Hex().c_str(), m.name.c_str(), m.vertices, m.landmarks, m.duration_s, m.distance_m,
                m.base_frame_known ? "known" : "unknown");
  }
  if (json) {
    nlohmann::json summary = StatisticsJson(s);
    summary["command"] = "stats";
    summary["map"] = path;
    PrintJsonLine(summary);
  }
  return 0;
}

}  // namespace longmap::cli
