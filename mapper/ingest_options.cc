// IngestOptions: validation and the yaml form (config/mapper/ingest.yaml documents every key).

#include <string>

#include "mapper/ingest.h"
#include "shared/core/text.h"

namespace longmap::mapper {

core::Status IngestOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(frontend.Validate().WithContext("IngestOptions.frontend"));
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
  reader->Read("use_stereo", &options->use_stereo);
  reader->Read("max_ground_truth_gap_s", &options->max_ground_truth_gap_s);
  int64_t id_seed = static_cast<int64_t>(options->id_seed);
  reader->Read("id_seed", &id_seed);
  if (id_seed < 0) reader->Fail("id_seed", "must be >= 0, got " + std::to_string(id_seed));
  options->id_seed = static_cast<uint64_t>(id_seed);

  vio::VisualFrontendOptions& fe = options->frontend;
  core::YamlOptionsReader& features = reader->Child("features");
  features.Read("max_features", &fe.tracker.detector.max_features);
  features.Read("grid_cols", &fe.tracker.detector.grid_cols);
  features.Read("grid_rows", &fe.tracker.detector.grid_rows);
  features.Read("nms_radius_px", &fe.tracker.detector.nms_radius_px);
  features.Read("fast_threshold", &fe.tracker.detector.fast_threshold);
  features.Read("min_fast_threshold", &fe.tracker.detector.min_fast_threshold);
  features.Read("klt_window_size_px", &fe.tracker.klt.window_size_px);
  features.Read("klt_max_level", &fe.tracker.klt.max_level);
  features.Read("max_forward_backward_error_px", &fe.tracker.klt.max_forward_backward_error_px);
  features.Read("ransac_threshold_px", &fe.tracker.ransac.threshold_px);
  features.Read("min_track_distance_px", &fe.tracker.min_track_distance_px);
  features.Read("gyro_prediction", &fe.gyro_prediction);
  features.Read("stereo_depth_prior_m", &fe.stereo.depth_prior_m);
  features.Read("stereo_max_epipolar_error_px", &fe.stereo.max_epipolar_error_px);

  vio::VioOptions& v = options->vio;
  core::YamlOptionsReader& vio = reader->Child("vio");
  vio.Read("max_keyframes", &v.max_keyframes);
  vio.Read("default_sigma_px", &v.default_sigma_px);
  vio.Read("max_landmarks", &v.landmarks.max_landmarks);
  vio.Read("max_window_landmarks", &v.landmarks.max_window_landmarks);
  vio.Read("keyframe_min_parallax_px", &v.keyframes.min_parallax_px);
  vio.Read("keyframe_min_shared_ratio", &v.keyframes.min_shared_ratio);
  vio.Read("keyframe_max_interval_s", &v.keyframes.max_interval_s);
  vio.Read("huber_px", &v.optimizer.huber_px);
  vio.Read("max_iterations", &v.optimizer.max_iterations);
  vio.Read("max_mono_iterations", &v.optimizer.max_mono_iterations);
  vio.Read("max_newest_only_iterations", &v.optimizer.max_newest_only_iterations);
  vio.Read("max_reprojection_error_px", &v.optimizer.max_reprojection_error_px);
  vio.Read("init_window_s", &v.init_window_s);
  vio.Read("mono_init_window_s", &v.mono_init_window_s);
  vio.Read("min_tracked_landmarks", &v.min_tracked_landmarks);
  vio.Read("max_weak_frames", &v.max_weak_frames);
  vio.Read("max_speed_mps", &v.max_speed_mps);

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

}  // namespace longmap::mapper
