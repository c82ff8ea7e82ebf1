// IngestOptions: validation and the yaml form (config/mapper/ingest.yaml documents every key).

#include <string>

#include "mapper/ingest/ingest.h"
#include "shared/core/text.h"
#include "shared/vio/odometry_options_io.h"

namespace longmap::ingest {

core::Status IngestOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(vio.Validate().WithContext("IngestOptions.vio"));
  LONGMAP_RETURN_IF_ERROR(brisk.Validate().WithContext("IngestOptions.brisk"));
  LONGMAP_RETURN_IF_ERROR(landmarks.Validate().WithContext("IngestOptions.landmarks"));
  if (!(max_ground_truth_gap_s > 0.0)) {
    return core::InvalidArgument(
        "IngestOptions: field 'max_ground_truth_gap_s': expected > 0 s, got " +
        core::FormatDouble(max_ground_truth_gap_s));
  }
  return core::Status::Ok();
}

core::Status ReadIngestOptions(core::YamlOptionsReader* reader, IngestOptions* options) {
  reader->Read("max_ground_truth_gap_s", &options->max_ground_truth_gap_s);
  int64_t id_seed = static_cast<int64_t>(options->id_seed);
  reader->Read("id_seed", &id_seed);
  if (id_seed < 0) reader->Fail("id_seed", "must be >= 0, got " + std::to_string(id_seed));
  options->id_seed = static_cast<uint64_t>(id_seed);
  LONGMAP_RETURN_IF_ERROR(vio::ReadOdometryOptions(&reader->Child("vio"), &options->vio));

  TrackLandmarkOptions& l = options->landmarks;
  core::YamlOptionsReader& landmarks = reader->Child("landmarks");
  landmarks.Read("min_observations", &l.min_observations);
  landmarks.Read("min_vertices", &l.min_vertices);
  landmarks.Read("min_ray_angle_deg", &l.min_ray_angle_deg);
  landmarks.Read("max_reprojection_error_px", &l.max_reprojection_error_px);
  landmarks.Read("max_refinement_iterations", &l.max_refinement_iterations);
  landmarks.Read("min_observers", &l.quality.min_observers);
  landmarks.Read("min_observation_angle_deg", &l.quality.min_observation_angle_deg);
  landmarks.Read("min_distance_m", &l.quality.min_distance_m);
  landmarks.Read("max_distance_m", &l.quality.max_distance_m);

  LONGMAP_RETURN_IF_ERROR(reader->Finish());
  return options->Validate();
}

core::Expected<IngestOptions> LoadIngestOptions(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const YAML::Node node, core::LoadYamlFile(path));
  core::YamlOptionsReader reader(node, path);
  IngestOptions options;
  LONGMAP_RETURN_IF_ERROR(ReadIngestOptions(&reader, &options));
  return options;
}

}  // namespace longmap::ingest
