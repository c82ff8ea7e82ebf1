// longmap retriangulate MAP -o OUT: every landmark from all its observations, then its quality
// (mapper/triangulation/triangulation.h).

#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/command_line.h"
#include "mapper/cli/map_io.h"
#include "mapper/triangulation/triangulation.h"
#include "shared/core/progress.h"

namespace longmap::cli {

int RunRetriangulate(int argc, char** argv) {
  CLI::App app{"Retriangulates every landmark from all its observations (linear N-view on bearings, "
               "then Levenberg-Marquardt on the reprojection error) and re-evaluates landmark "
               "quality with the default rules (see filter-landmarks).",
               "longmap retriangulate"};
  std::string path, out;
  bool json = false;
  triangulation::TriangulationOptions options;
  app.add_option("map", path, "input map file")->required();
  app.add_option("-o,--output", out, "output map file")->required();
  AddJsonFlag(&app, &json);
  if (const std::optional<int> exit_code = ParseCommandLine(&app, argc, argv)) return *exit_code;
  core::Expected<map::Map> map = LoadMapWithProgress(path);
  if (!map.ok()) return Fail("retriangulate", map.status().ToString());
  core::ProgressOptions progress_options;
  progress_options.label = "landmarks";
  progress_options.total = static_cast<int64_t>(map->num_landmarks());
  core::ProgressReporter progress(progress_options);
  const auto result = triangulation::RetriangulateLandmarks(&*map, options, &progress);
  progress.Finish();
  if (!result.ok()) return Fail("retriangulate", path + ": " + result.status().ToString());
  if (const core::Status saved = SaveMapWithProgress(*map, out); !saved.ok()) {
    return Fail("retriangulate", saved.ToString());
  }
  std::printf("%s -> %s: %ld triangulated, %ld failed (left unchanged); %ld good, %ld bad; mean "
              "reprojection error %.3f px\n",
              path.c_str(), out.c_str(), result->triangulated, result->failed, result->good, result->bad,
              result->mean_reprojection_error_px);
  if (json) {
    PrintJsonLine({{"command", "retriangulate"},
                   {"map", path},
                   {"output", out},
                   {"triangulated", result->triangulated},
                   {"failed", result->failed},
                   {"good", result->good},
                   {"bad", result->bad},
                   {"mean_reprojection_error_px", result->mean_reprojection_error_px}});
  }
  return 0;
}

}  // namespace longmap::cli
