// longmap export-loc MAP -o LOCMAP [--projection FILE]: the localization map longmapd loads
// (shared/loc/localization_map.h).

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/map_io.h"
#include "shared/loc/localization_map.h"

#ifndef LONGMAP_DEFAULT_PROJECTION
#error "LONGMAP_DEFAULT_PROJECTION must name the projection shipped in config/loc/"
#endif

namespace longmap::cli {

int RunExportLoc(int argc, char** argv) {
  CLI::App app{"Exports the localization map of a map: its good landmarks (with --min-observers observations) "
               "in the global frame, every observation's descriptor raw and projected with its landmark and "
               "keyframe, the projection and the trained inverted multi-index, and per keyframe the estimated "
               "pose (and the ground truth, when the map has it, for evaluation).",
               "longmap export-loc"};
  std::string path, out;
  std::string projection_path = LONGMAP_DEFAULT_PROJECTION;
  bool json = false;
  bool include_unknown = false;
  loc::LocalizationMapOptions options;
  app.add_option("map", path, "input map file")->required();
  app.add_option("-o,--output", out, "localization map file to write")->required();
  app.add_option("--projection", projection_path, "descriptor projection (train-projection)")->capture_default_str();
  app.add_option("--min-observers", options.min_observers, "observations a landmark needs")->capture_default_str();
  app.add_option("--words", options.index.num_words,
                 "index words per half (at most; small maps use about sqrt(observations))")
      ->capture_default_str();
  app.add_flag("--include-unknown", include_unknown,
               "also export landmarks of unknown quality (not run through filter-landmarks)");
  app.add_flag("--json", json, "print one JSON object as the last line of stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  options.good_landmarks_only = !include_unknown;
  if (const core::Status valid = options.Validate(); !valid.ok()) return Fail("export-loc", valid.ToString());
  const auto projection = loc::DescriptorProjection::Load(projection_path);
  if (!projection.ok()) return Fail("export-loc", projection.status().ToString());
  core::Expected<map::Map> map = LoadMapWithProgress(path);
  if (!map.ok()) return Fail("export-loc", map.status().ToString());
  loc::LocalizationMapBuildSummary summary;
  const auto loc_map = loc::BuildLocalizationMap(*map, *projection, options, &summary);
  if (!loc_map.ok()) return Fail("export-loc", path + ": " + loc_map.status().ToString());
  if (const core::Status saved = loc::SaveLocalizationMap(*loc_map, out); !saved.ok()) {
    return Fail("export-loc", saved.ToString());
  }
  std::printf("%s -> %s: %zu landmarks, %zu observations, %zu keyframes (%zu with ground truth), %d words per half\n",
              path.c_str(), out.c_str(), loc_map->num_landmarks(), loc_map->num_observations(),
              loc_map->num_keyframes(), loc_map->num_keyframes_with_ground_truth(), summary.num_words);
  if (json) {
    PrintJsonLine({{"command", "export-loc"},
                   {"map", path},
                   {"output", out},
                   {"projection", projection_path},
                   {"landmarks", loc_map->num_landmarks()},
                   {"observations", loc_map->num_observations()},
                   {"keyframes", loc_map->num_keyframes()},
                   {"keyframes_with_ground_truth", loc_map->num_keyframes_with_ground_truth()},
                   {"words_per_half", summary.num_words},
                   {"index_bytes", loc_map->index().MemoryBytes()},
                   {"rejected",
                    {{"bad_quality", summary.landmarks_bad_quality},
                     {"few_observers", summary.landmarks_few_observers},
                     {"unanchored", summary.landmarks_unanchored}}}});
  }
  return 0;
}

}  // namespace longmap::cli
