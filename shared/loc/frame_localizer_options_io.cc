#include "shared/loc/frame_localizer_options_io.h"

#include "shared/features/feature_options_io.h"

namespace longmap::loc {
namespace {

void ReadRetrieval(core::YamlOptionsReader* reader, MultiIndexQueryOptions* options) {
  reader->Read("num_neighbors", &options->num_neighbors);
  reader->Read("words_per_half", &options->words_per_half);
  reader->Read("max_cells", &options->max_cells);
  reader->Read("max_candidates", &options->max_candidates);
  if (reader->Has("ranking")) {
    std::string name;
    reader->Read("ranking", &name);
    const auto ranking = CandidateRankingFromName(name);
    if (ranking.ok()) {
      options->ranking = *ranking;
    } else {
      reader->Fail("ranking", "must be 'hamming' or 'projected_l2', got '" + name + "'");
    }
  }
  reader->Read("max_hamming_distance", &options->max_hamming_distance);
}

void ReadCovisibility(core::YamlOptionsReader* reader, CovisibilityOptions* options) {
  reader->Read("keyframe_fraction", &options->keyframe_fraction);
  reader->Read("min_keyframes", &options->min_keyframes);
  reader->Read("min_component_matches", &options->min_component_matches);
}

void ReadRansac(core::YamlOptionsReader* reader, AbsolutePoseRansacOptions* options) {
  reader->Read("pixel_sigma", &options->pixel_sigma);
  reader->Read("max_iterations", &options->max_iterations);
  reader->Read("confidence", &options->confidence);
  reader->Read("min_inliers", &options->min_inliers);
  reader->Read("min_inlier_ratio", &options->min_inlier_ratio);
  reader->Read("refine", &options->refine);
  int64_t seed = static_cast<int64_t>(options->seed);
  reader->Read("seed", &seed);
  if (seed < 0) {
    reader->Fail("seed", "must be >= 0, got " + std::to_string(seed));
  } else {
    options->seed = static_cast<uint64_t>(seed);
  }
}

}  // namespace

void ReadFrameLocalizerOptions(core::YamlOptionsReader* reader, FrameLocalizerOptions* options) {
  reader->Read("camera_index", &options->camera_index);
  if (reader->Has("keypoints")) {
    std::string name;
    reader->Read("keypoints", &name);
    const auto source = KeypointSourceFromName(name);
    if (source.ok()) {
      options->keypoints = *source;
    } else {
      reader->Fail("keypoints", "must be 'tracked' or 'detected', got '" + name + "'");
    }
  }
  reader->Read("max_keypoints", &options->max_keypoints);
  reader->Read("min_keypoints", &options->min_keypoints);
  features::ReadGridDetectorOptions(&reader->Child("detector"), &options->detector);
  features::ReadBriskDescriberOptions(&reader->Child("brisk"), &options->brisk);
  ReadRetrieval(&reader->Child("retrieval"), &options->localizer.retrieval);
  ReadCovisibility(&reader->Child("covisibility"), &options->localizer.covisibility);
  ReadRansac(&reader->Child("ransac"), &options->localizer.ransac);
}

core::Expected<FrameLocalizerOptions> LoadFrameLocalizerOptions(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const YAML::Node root, core::LoadYamlFile(path));
  core::YamlOptionsReader reader(root, path);
  if (!reader.Has("localizer")) {
    return core::InvalidArgument(path + ": no 'localizer' section");
  }
  // Only this child is finished: the root's other keys are never checked for being read.
  core::YamlOptionsReader& section = reader.Child("localizer");
  FrameLocalizerOptions options;
  ReadFrameLocalizerOptions(&section, &options);
  LONGMAP_RETURN_IF_ERROR(section.Finish());
  LONGMAP_RETURN_IF_ERROR(options.Validate().WithContext(path + ": localizer"));
  return options;
}

}  // namespace longmap::loc
