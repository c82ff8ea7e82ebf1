// longmap merge-landmarks MAP -o OUT: landmarks matched by the loop detector merged into one
// (mapper/landmark_merging/landmark_merging.h).

#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "mapper/cli/map_io.h"
#include "mapper/landmark_merging/landmark_merging.h"
#include "mapper/loop_closure/loop_detection.h"
#include "shared/core/progress.h"

namespace longmap::cli {

int RunMergeLandmarks(int argc, char** argv) {
  CLI::App app{"Runs the loop detector over the anchored missions and merges every pair of "
               "landmarks it matched (the same point seen in two missions or on a revisit) into "
               "the better-observed one: observations move with their backlinks, none is lost, "
               "the position becomes the observation-weighted mean in the kept landmark's mission "
               "frame. Matches farther apart than --max-distance-m are rejected.",
               "longmap merge-landmarks"};
  std::string path, out, projection_file;
  bool json = false;
  loop_closure::LoopDetectionOptions detection;
  landmark_merging::LandmarkMergingOptions options;
  app.add_option("map", path, "input map file")->required();
  app.add_option("-o,--output", out, "output map file")->required();
  app.add_option("--projection", projection_file,
                 "descriptor projection file (train-projection); default: learned from the map's tracks");
  app.add_option("--min-time-separation-s", detection.min_time_separation_s,
                 "same-mission keyframes closer in time are not matched, s")
      ->capture_default_str();
  app.add_option("--max-distance-m", options.max_distance_m, "largest distance between merged landmarks, m")
      ->capture_default_str();
  AddJsonFlag(&app, &json);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  if (const core::Status valid = detection.Validate(); !valid.ok()) return Fail("merge-landmarks", valid.ToString());
  if (const core::Status valid = options.Validate(); !valid.ok()) return Fail("merge-landmarks", valid.ToString());
  core::Expected<map::Map> map = LoadMapWithProgress(path);
  if (!map.ok()) return Fail("merge-landmarks", map.status().ToString());
  auto projection = loop_closure::LoadOrTrainProjection(*map, projection_file);
  if (!projection.ok()) return Fail("merge-landmarks", projection.status().ToString());

  core::ProgressOptions progress_options;
  progress_options.label = "frames queried";
  core::ProgressReporter progress(progress_options);
  auto matches = loop_closure::DetectLoopClosures(*map, detection, &*projection, &progress);
  progress.Finish();
  if (!matches.ok()) return Fail("merge-landmarks", path + ": " + matches.status().ToString());
  const size_t observations_before = map->num_observations();
  auto report = landmark_merging::MergeLandmarks(&*map, matches->landmark_matches, options);
  if (!report.ok()) return Fail("merge-landmarks", path + ": " + report.status().ToString());
  if (const core::Status saved = SaveMapWithProgress(*map, out); !saved.ok()) {
    return Fail("merge-landmarks", saved.ToString());
  }
  const landmark_merging::LandmarkMergingReport& r = *report;
  std::printf("%s -> %s: %ld matches, %ld landmarks merged into %ld (%ld across missions), %ld rejected by "
              "distance; %zu -> %zu observations\n",
              path.c_str(), out.c_str(), r.matches, r.landmarks_merged, r.groups, r.across_missions,
              r.rejected_distance, observations_before, map->num_observations());
  if (json) {
    PrintJsonLine({{"command", "merge-landmarks"},
                   {"map", path},
                   {"output", out},
                   {"matches", r.matches},
                   {"merged_landmarks", r.landmarks_merged},
                   {"groups", r.groups},
                   {"across_missions", r.across_missions},
                   {"rejected_distance", r.rejected_distance},
                   {"rejected_missing", r.rejected_missing},
                   {"rejected_unanchored", r.rejected_unanchored},
                   {"observations_moved", r.observations_moved},
                   {"observations_before", observations_before},
                   {"observations_after", map->num_observations()},
                   {"after", StatisticsJson(map::ComputeStatistics(*map))}});
  }
  return 0;
}

}  // namespace longmap::cli
