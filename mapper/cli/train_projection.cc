// longmap train-projection MAP -o FILE: the discriminative descriptor projection (Lynen et al. 2014,
// shared/loc/descriptor_projection.h) learned from the feature tracks of a map: the observations
// of each landmark the localization map would keep form one track. With --synthetic, from the
// tracks of shared/sim's synthetic BRISK-like appearance model instead (no map needed).

#include <algorithm>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "mapper/cli/command.h"
#include "mapper/cli/map_io.h"
#include "shared/loc/descriptor_projection.h"
#include "shared/loc/localization_map.h"
#include "shared/sim/synthetic_map.h"

namespace longmap::cli {

int RunTrainProjection(int argc, char** argv) {
  CLI::App app{"Learns the projection of 512-bit BRISK descriptors to a low-dimensional Euclidean space in "
               "which observations of one landmark are close and of different landmarks far, from the map's "
               "landmarks (good quality, enough observers, as export-loc selects them).",
               "longmap train-projection"};
  std::string path, out;
  bool json = false;
  bool include_unknown = false;
  loc::LocalizationMapOptions selection;
  loc::ProjectionTrainingOptions training;
  bool synthetic = false;
  int synthetic_landmarks = 43500;
  app.add_option("map", path, "input map file");
  app.add_flag("--synthetic", synthetic, "train on a synthetic map of BRISK-like descriptors instead of MAP");
  app.add_option("--synthetic-landmarks", synthetic_landmarks, "landmarks of the synthetic map")
      ->capture_default_str();
  app.add_option("-o,--output", out, "projection file to write")->required();
  app.add_option("--dimension", training.target_dimension, "output dimensions")->capture_default_str();
  app.add_option("--min-track-length", training.min_track_length, "observations a training track needs")
      ->capture_default_str();
  app.add_option("--min-observers", selection.min_observers, "observations a landmark needs")->capture_default_str();
  app.add_flag("--include-unknown", include_unknown,
               "also use landmarks of unknown quality (not run through filter-landmarks)");
  app.add_flag("--json", json, "print one JSON object as the last line of stdout");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  selection.good_landmarks_only = !include_unknown;
  if (const core::Status valid = training.Validate(); !valid.ok()) return Fail("train-projection", valid.ToString());
  if (synthetic == !path.empty()) return Fail("train-projection", "give either MAP or --synthetic");
  core::Expected<loc::TrackDescriptors> tracks = core::InvalidArgument("no tracks");
  if (synthetic) {
    if (synthetic_landmarks < 100) return Fail("train-projection", "--synthetic-landmarks must be >= 100");
    sim::SyntheticMapOptions options;
    options.num_landmarks = synthetic_landmarks;
    options.num_keyframes = std::max(10, synthetic_landmarks / 20);  // the paper's landmarks per keyframe
    sim::SyntheticMap generated = sim::GenerateSyntheticMap(options, sim::AppearanceModel{sim::AppearanceModelOptions{}});
    tracks = loc::TrackDescriptors{std::move(generated.database.descriptors), std::move(generated.database.landmark_of)};
    path = "synthetic";
  } else {
    core::Expected<map::Map> map = LoadMapWithProgress(path);
    if (!map.ok()) return Fail("train-projection", map.status().ToString());
    tracks = loc::CollectTrackDescriptors(*map, selection);
    if (!tracks.ok()) return Fail("train-projection", path + ": " + tracks.status().ToString());
  }
  loc::ProjectionTrainingSummary summary;
  const auto projection = loc::DescriptorProjection::Train(tracks->descriptors, tracks->track_ids, training, &summary);
  if (!projection.ok()) return Fail("train-projection", path + ": " + projection.status().ToString());
  if (const core::Status saved = projection->Save(out); !saved.ok()) return Fail("train-projection", saved.ToString());
  std::printf("%s -> %s: %d-D projection from %d tracks (%ld descriptors), top eigenvalue %.2f\n", path.c_str(),
              out.c_str(), projection->dimension(), summary.num_tracks, summary.num_track_descriptors,
              summary.eigenvalues.empty() ? 0.0 : summary.eigenvalues.front());
  if (json) {
    PrintJsonLine({{"command", "train-projection"},
                   {"map", path},
                   {"output", out},
                   {"dimension", projection->dimension()},
                   {"tracks", summary.num_tracks},
                   {"track_descriptors", summary.num_track_descriptors},
                   {"all_descriptors", summary.num_all_descriptors},
                   {"eigenvalues", summary.eigenvalues}});
  }
  return 0;
}

}  // namespace longmap::cli
