// longmap build MAP... -o OUT: the multi-session map-building pipeline
// (mapper/build_pipeline/build_pipeline.h).

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mapper/build_pipeline/build_pipeline.h"
#include "mapper/cli/command.h"
#include "mapper/cli/map_io.h"
#include "shared/core/progress.h"
#include "shared/core/resource_usage.h"

namespace longmap::cli {

int RunBuild(int argc, char** argv) {
  CLI::App app{"Builds one multi-session map from single-session maps: joins them, then runs the "
               "pipeline's steps in order (default: keyframe, filter_landmarks, align, relax, "
               "merge_landmarks, retriangulate, optimize, filter_landmarks, summarize when "
               "summarize.keep > 0). --pipeline names a yaml file in the form of "
               "config/mapper/pipeline.yaml (whose values are the defaults); unknown keys are "
               "errors. With ground truth in the maps, the vertex ATE after one SE3 alignment of "
               "all anchored missions together is reported.",
               "longmap build"};
  std::vector<std::string> paths;
  std::string out, pipeline_path, projection_file;
  bool json = false;
  app.add_option("maps", paths, "input map files (joined in this order)")->required();
  app.add_option("-o,--output", out, "output map file")->required();
  app.add_option("--pipeline", pipeline_path, "pipeline yaml (default: the built-in defaults)");
  app.add_option("--projection", projection_file,
                 "descriptor projection file (overrides the pipeline's projection_file)");
  app.add_flag("--json", json, "print one JSON object as the last line of stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  build_pipeline::BuildPipelineOptions options;
  if (!pipeline_path.empty()) {
    auto loaded = build_pipeline::LoadBuildPipelineOptions(pipeline_path);
    if (!loaded.ok()) return Fail("build", loaded.status().ToString());
    options = std::move(loaded).value();
  }
  if (!projection_file.empty()) options.projection_file = projection_file;
  if (const core::Status valid = options.Validate(); !valid.ok()) return Fail("build", valid.ToString());

  std::vector<map::Map> maps;
  for (const std::string& path : paths) {
    core::Expected<map::Map> map = LoadMapWithProgress(path);
    if (!map.ok()) return Fail("build", map.status().ToString());
    maps.push_back(std::move(map).value());
  }
  map::Map built;
  // Every step reports on stderr: a bar on a terminal, a line every 2 s otherwise.
  const build_pipeline::StepProgressFactory progress = [](const core::ProgressOptions& o) {
    return std::make_unique<core::ProgressReporter>(o);
  };
  auto report = build_pipeline::RunBuildPipeline(std::move(maps), options, &built, progress);
  if (!report.ok()) return Fail("build", report.status().ToString());
  if (const core::Status saved = SaveMapWithProgress(built, out); !saved.ok()) return Fail("build", saved.ToString());

  const build_pipeline::BuildReport& r = *report;
  const double peak_rss_mb = core::PeakRssMb();
  std::printf("%zu maps -> %s: %d missions (%d aligned), %ld vertices, %ld landmarks, %ld merged, %ld loop edges, "
              "%.1f s, peak RSS %.0f MB\n",
              paths.size(), out.c_str(), r.missions, r.aligned_missions, static_cast<long>(r.vertices),
              static_cast<long>(r.landmarks), static_cast<long>(r.merged_landmarks), static_cast<long>(r.loop_edges),
              r.seconds, peak_rss_mb);
  for (const build_pipeline::StepReport& step : r.steps) {
    std::printf("  %-17s %8.2f s  %s\n", step.name.c_str(), step.seconds, step.summary.c_str());
  }
  for (const map::MissionId& id : r.unaligned_missions) std::printf("  unaligned: %s\n", id.Hex().c_str());
  if (r.ate_rmse_m.has_value()) {
    std::printf("  vertex ATE %.4f m rmse over %ld vertices, %.1f m travelled (%.3f%%)\n", *r.ate_rmse_m,
                static_cast<long>(r.ate_vertices), r.ground_truth_distance_m,
                r.ground_truth_distance_m > 0.0 ? 100.0 * *r.ate_rmse_m / r.ground_truth_distance_m : 0.0);
  }
  if (json) {
    nlohmann::json steps = nlohmann::json::array();
    for (const build_pipeline::StepReport& step : r.steps) {
      steps.push_back({{"name", step.name}, {"seconds", step.seconds}, {"summary", step.summary},
                       {"skipped", step.skipped}});
    }
    nlohmann::json unaligned = nlohmann::json::array();
    for (const map::MissionId& id : r.unaligned_missions) unaligned.push_back(id.Hex());
    nlohmann::json summary = {{"command", "build"},
                              {"output", out},
                              {"missions", r.missions},
                              {"aligned_missions", r.aligned_missions},
                              {"unaligned_missions", unaligned},
                              {"vertices", r.vertices},
                              {"landmarks", r.landmarks},
                              {"merged_landmarks", r.merged_landmarks},
                              {"loop_edges", r.loop_edges},
                              {"seconds", r.seconds},
                              {"peak_rss_mb", peak_rss_mb},
                              {"steps", steps}};
    if (r.ate_rmse_m.has_value()) {
      summary["ate_rmse_m"] = *r.ate_rmse_m;
      summary["ate_vertices"] = r.ate_vertices;
      summary["ground_truth_distance_m"] = r.ground_truth_distance_m;
      summary["ate_percent"] = r.ground_truth_distance_m > 0.0 ? 100.0 * *r.ate_rmse_m / r.ground_truth_distance_m : 0.0;
    }
    PrintJsonLine(summary);
  }
  return 0;
}

}  // namespace longmap::cli
