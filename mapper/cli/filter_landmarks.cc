// longmap filter-landmarks MAP -o OUT: maplab's landmark quality
// (mapper/landmark_quality/landmark_quality.h).

#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "mapper/cli/map_io.h"
#include "mapper/landmark_quality/landmark_quality.h"

namespace longmap::cli {

int RunFilterLandmarks(int argc, char** argv) {
  CLI::App app{"Marks every landmark good or bad by maplab's rules: bad with fewer observations "
               "than --min-observers, a largest angle between observation rays under "
               "--min-angle-deg, or a closest observer (signed distance: behind the camera is "
               "negative) nearer than --min-distance-m or farther than --max-distance-m. With "
               "--remove, bad landmarks are deleted instead.",
               "longmap filter-landmarks"};
  std::string path, out;
  bool json = false;
  bool remove = false;
  landmark_quality::LandmarkQualityOptions options;
  app.add_option("map", path, "input map file")->required();
  app.add_option("-o,--output", out, "output map file")->required();
  app.add_option("--min-observers", options.min_observers, "observations a good landmark needs")
      ->capture_default_str();
  app.add_option("--min-angle-deg", options.min_observation_angle_deg,
                 "largest pairwise angle between observation rays a good landmark needs, deg")
      ->capture_default_str();
  app.add_option("--min-distance-m", options.min_distance_m, "nearest allowed closest observer, m")
      ->capture_default_str();
  app.add_option("--max-distance-m", options.max_distance_m, "farthest allowed closest observer, m")
      ->capture_default_str();
  app.add_flag("--remove", remove, "delete bad landmarks (and their observations)");
  AddJsonFlag(&app, &json);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  if (const core::Status valid = options.Validate(); !valid.ok()) return Fail("filter-landmarks", valid.ToString());
  core::Expected<map::Map> map = LoadMapWithProgress(path);
  if (!map.ok()) return Fail("filter-landmarks", map.status().ToString());
  const auto result = landmark_quality::UpdateLandmarkQuality(&*map, options, remove);
  if (!result.ok()) return Fail("filter-landmarks", path + ": " + result.status().ToString());
  if (const core::Status saved = SaveMapWithProgress(*map, out); !saved.ok()) {
    return Fail("filter-landmarks", saved.ToString());
  }
  std::printf("%s -> %s: %ld good, %ld bad landmarks%s\n", path.c_str(), out.c_str(), result->good, result->bad,
              remove ? " (bad ones removed)" : "");
  if (json) {
    PrintJsonLine({{"command", "filter-landmarks"},
                   {"map", path},
                   {"output", out},
                   {"good", result->good},
                   {"bad", result->bad},
                   {"removed", result->removed},
                   {"after", StatisticsJson(map::ComputeStatistics(*map))}});
  }
  return 0;
}

}  // namespace longmap::cli
