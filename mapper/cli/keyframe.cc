// longmap keyframe MAP -o OUT: maplab's keyframing heuristic (mapper/keyframing/keyframing.h).

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/map_io.h"
#include "mapper/keyframing/keyframing.h"
#include "shared/core/progress.h"

namespace longmap::cli {

int RunKeyframe(int argc, char** argv) {
  CLI::App app{"Keeps keyframes by maplab's heuristic (tested in this order: every n-th, shared "
               "landmarks, distance, rotation; first and last always kept), then keeps the fewest "
               "extra vertices (greedy cover) so that every landmark not marked bad with at least "
               "--kf-min-landmark-observations observations keeps that many, and merges the other vertices into the keyframe "
               "before them: IMU edges concatenated, relative-pose edges composed. Kept vertices "
               "keep all their observations; a dropped vertex's keypoints leave with it; a landmark "
               "left with no observation is removed.",
               "longmap keyframe"};
  std::string path, out;
  bool json = false;
  keyframing::KeyframingOptions options;
  app.add_option("map", path, "input map file")->required();
  app.add_option("-o,--output", out, "output map file")->required();
  app.add_option("--kf-distance-m", options.kf_distance_m, "keyframe at this translation from the last, m")
      ->capture_default_str();
  app.add_option("--kf-rotation-deg", options.kf_rotation_deg, "keyframe at this rotation from the last, deg")
      ->capture_default_str();
  app.add_option("--kf-every-nth", options.kf_every_nth, "keyframe after this many consecutive dropped vertices")
      ->capture_default_str();
  app.add_option("--kf-min-shared", options.kf_min_shared_landmarks,
                 "keyframe when fewer landmarks than this are co-observed with the last")
      ->capture_default_str();
  app.add_option("--kf-min-landmark-observations", options.kf_min_landmark_observations,
                 "a landmark not marked bad with at least this many observations keeps this many (0: maplab's rules only)")
      ->capture_default_str();
  app.add_flag("--json", json, "print one JSON object as the last line of stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (const core::Status valid = options.Validate(); !valid.ok()) return Fail("keyframe", valid.ToString());
  core::Expected<map::Map> map = LoadMapWithProgress(path);
  if (!map.ok()) return Fail("keyframe", map.status().ToString());

  core::ProgressOptions progress_options;
  progress_options.label = "vertices merged";
  core::ProgressReporter progress(progress_options);
  const core::Expected<keyframing::KeyframingResult> result =
      keyframing::KeyframeMap(&*map, options, &progress);
  progress.Finish();
  if (!result.ok()) return Fail("keyframe", path + ": " + result.status().ToString());
  if (const core::Status saved = SaveMapWithProgress(*map, out); !saved.ok()) return Fail("keyframe", saved.ToString());

  const keyframing::KeyframingResult& r = *result;
  std::printf("%s -> %s: %ld -> %ld vertices (%ld kept for landmark support), %ld -> %ld observations "
              "(%ld of dropped vertices), %ld orphaned landmarks removed, %ld IMU and %ld relative-pose edges "
              "merged\n",
              path.c_str(), out.c_str(), r.vertices_before, r.vertices_after, r.support_keyframes,
              r.observations_before, r.observations_after, r.observations_removed, r.landmarks_removed,
              r.imu_edges_merged, r.relative_pose_edges_merged);
  if (json) {
    PrintJsonLine({{"command", "keyframe"},
                   {"map", path},
                   {"output", out},
                   {"vertices_before", r.vertices_before},
                   {"vertices_after", r.vertices_after},
                   {"support_keyframes", r.support_keyframes},
                   {"observations_before", r.observations_before},
                   {"observations_after", r.observations_after},
                   {"observations_removed", r.observations_removed},
                   {"landmarks_removed", r.landmarks_removed},
                   {"imu_edges_merged", r.imu_edges_merged},
                   {"relative_pose_edges_merged", r.relative_pose_edges_merged},
                   {"relative_pose_edges_dropped", r.relative_pose_edges_dropped},
                   {"loop_closure_edges_removed", r.loop_closure_edges_removed},
                   {"after", StatisticsJson(map::ComputeStatistics(*map))}});
  }
  return 0;
}

}  // namespace longmap::cli
