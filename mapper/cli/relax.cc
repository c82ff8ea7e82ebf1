// longmap relax MAP -o OUT: loop closure + robust pose-graph relaxation
// (mapper/loop_closure/relaxation.h).

#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "mapper/cli/map_io.h"
#include "mapper/loop_closure/relaxation.h"
#include "shared/core/progress.h"

namespace longmap::cli {

int RunRelax(int argc, char** argv) {
  CLI::App app{"Detects loop closures inside and across the anchored missions (each vertex against "
               "the other vertices, its own mission's within --min-time-separation-s excluded), adds "
               "a loop-closure edge per verified revisit, optimizes the pose graph of relative-pose "
               "(or IMU-derived) edges and loop edges with switchable constraints, and writes the "
               "poses back. Each landmark moves with the correction of its first observer in its "
               "own mission.",
               "longmap relax"};
  std::string path, out, projection_file, robust = "switchable";
  bool json = false;
  bool drop_loop_edges = false;
  loop_closure::RelaxationOptions options;
  app.add_option("map", path, "input map file")->required();
  app.add_option("-o,--output", out, "output map file")->required();
  app.add_option("--projection", projection_file,
                 "descriptor projection file (train-projection); default: learned from the map's tracks");
  app.add_option("--min-time-separation-s", options.detection.min_time_separation_s,
                 "same-mission keyframes closer in time are not loop candidates, s")
      ->capture_default_str();
  app.add_option("--vertex-stride", options.detection.vertex_stride, "query every n-th vertex")
      ->capture_default_str();
  app.add_option("--robust", robust, "loop-edge treatment: none, switchable or cauchy")->capture_default_str();
  app.add_option("--iterations", options.optimizer.max_iterations, "Levenberg-Marquardt iterations at most")
      ->capture_default_str();
  app.add_flag("--drop-loop-edges", drop_loop_edges, "remove the loop-closure edges after relaxing (maplab)");
  AddJsonFlag(&app, &json);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  auto kernel = posegraph::RobustKernelFromName(robust);
  if (!kernel.ok()) return Fail("relax", kernel.status().ToString());
  options.optimizer.robust = *kernel;
  options.keep_loop_closure_edges = !drop_loop_edges;
  if (const core::Status valid = options.Validate(); !valid.ok()) return Fail("relax", valid.ToString());
  core::Expected<map::Map> map = LoadMapWithProgress(path);
  if (!map.ok()) return Fail("relax", map.status().ToString());
  auto projection = loop_closure::LoadOrTrainProjection(*map, projection_file);
  if (!projection.ok()) return Fail("relax", projection.status().ToString());

  map::IdGenerator ids = map::IdGenerator::FromEntropy();
  core::ProgressOptions progress_options;
  progress_options.label = "frames queried";
  core::ProgressReporter progress(progress_options);
  auto report = loop_closure::RelaxMap(&*map, options, &ids, &*projection, &progress);
  progress.Finish();
  if (!report.ok()) return Fail("relax", path + ": " + report.status().ToString());
  if (const core::Status saved = SaveMapWithProgress(*map, out); !saved.ok()) return Fail("relax", saved.ToString());

  const loop_closure::RelaxationReport& r = *report;
  std::printf("%s -> %s: %d of %d frames localized, %d loop edges added, %zu landmark matches; %s\n", path.c_str(),
              out.c_str(), r.detection.localized_frames, r.detection.queried_frames, r.loop_edges_added,
              r.detection.landmark_matches.size(), r.optimized ? "relaxed" : "nothing to relax");
  if (r.optimized) {
    std::printf("  cost %.6g -> %.6g in %d iterations, %zu loops switched off, largest correction %.3f m\n",
                r.solve.initial_cost, r.solve.final_cost, r.solve.iterations, r.solve.loops_switched_off,
                r.max_vertex_correction_m);
  }
  if (json) {
    PrintJsonLine({{"command", "relax"},
                   {"map", path},
                   {"output", out},
                   {"queried_frames", r.detection.queried_frames},
                   {"localized_frames", r.detection.localized_frames},
                   {"loop_edges_added", r.loop_edges_added},
                   {"loop_edges", r.loop_edges_total},
                   {"landmark_matches", r.detection.landmark_matches.size()},
                   {"optimized", r.optimized},
                   {"initial_cost", r.solve.initial_cost},
                   {"final_cost", r.solve.final_cost},
                   {"iterations", r.solve.iterations},
                   {"loops_switched_off", r.solve.loops_switched_off},
                   {"max_vertex_correction_m", r.max_vertex_correction_m},
                   {"landmarks_moved", r.landmarks_moved},
                   {"after", StatisticsJson(map::ComputeStatistics(*map))}});
  }
  return 0;
}

}  // namespace longmap::cli
