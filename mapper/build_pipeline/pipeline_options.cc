// BuildPipelineOptions: validation and the yaml form (config/mapper/pipeline.yaml documents
// every key). One reader function per step's options, so the file's layout mirrors the structs.

#include <string>
#include <vector>

#include "mapper/build_pipeline/build_pipeline.h"
#include "shared/core/text.h"

namespace longmap::build_pipeline {
namespace {

void ReadKeyframing(core::YamlOptionsReader* r, keyframing::KeyframingOptions* o) {
  r->Read("kf_distance_m", &o->kf_distance_m);
  r->Read("kf_rotation_deg", &o->kf_rotation_deg);
  r->Read("kf_every_nth", &o->kf_every_nth);
  r->Read("kf_min_shared_landmarks", &o->kf_min_shared_landmarks);
  r->Read("keep_loop_closure_vertices", &o->keep_loop_closure_vertices);
  r->Read("kf_min_landmark_observations", &o->kf_min_landmark_observations);
}

void ReadQuality(core::YamlOptionsReader* r, landmark_quality::LandmarkQualityOptions* o) {
  r->Read("min_observers", &o->min_observers);
  r->Read("min_observation_angle_deg", &o->min_observation_angle_deg);
  r->Read("min_distance_m", &o->min_distance_m);
  r->Read("max_distance_m", &o->max_distance_m);
}

// The place-recognition keys shared by align and relax.
void ReadPlaceRecognition(core::YamlOptionsReader* r, loop_closure::PlaceDatabaseOptions* database,
                          loop_closure::PlaceQueryOptions* query) {
  r->Read("database_min_observers", &database->min_observers);
  r->Read("database_good_landmarks_only", &database->good_landmarks_only);
  r->Read("num_words", &database->index.num_words);
  r->Read("num_neighbors", &query->retrieval.num_neighbors);
  r->Read("max_hamming_distance", &query->retrieval.max_hamming_distance);
  r->Read("covisibility_min_component_matches", &query->covisibility.min_component_matches);
  r->Read("ransac_pixel_sigma", &query->ransac.pixel_sigma);
  r->Read("ransac_min_inliers", &query->ransac.min_inliers);
  r->Read("ransac_min_inlier_ratio", &query->ransac.min_inlier_ratio);
}

void ReadAlignment(core::YamlOptionsReader* r, alignment::MissionAlignmentOptions* o) {
  ReadPlaceRecognition(r, &o->database, &o->query);
  r->Read("vertex_stride", &o->vertex_stride);
  r->Read("min_localized_frames", &o->min_localized_frames);
  alignment::TransformRansacOptions& t = o->ransac;
  r->Read("ransac_iterations", &t.max_iterations);
  r->Read("max_translation_m", &t.max_translation_m);
  r->Read("max_rotation_deg", &t.max_rotation_deg);
  r->Read("min_inlier_ratio", &t.min_inlier_ratio);
  r->Read("min_inliers", &t.min_inliers);
  r->Read("yaw_only", &t.yaw_only);
  r->Read("floor_translation_sigma_m", &t.floor_translation_sigma_m);
  r->Read("floor_rotation_sigma_deg", &t.floor_rotation_sigma_deg);
}

void ReadRelaxation(core::YamlOptionsReader* r, loop_closure::RelaxationOptions* o) {
  loop_closure::LoopDetectionOptions& d = o->detection;
  ReadPlaceRecognition(r, &d.database, &d.query);
  r->Read("min_time_separation_s", &d.min_time_separation_s);
  r->Read("within_missions", &d.within_missions);
  r->Read("across_missions", &d.across_missions);
  r->Read("vertex_stride", &d.vertex_stride);
  r->Read("edge_min_inliers", &d.edge_min_inliers);
  r->Read("edge_min_inlier_ratio", &d.edge_min_inlier_ratio);
  r->Read("edge_floor_translation_sigma_m", &d.edge_floor_translation_sigma_m);
  r->Read("edge_floor_rotation_sigma_deg", &d.edge_floor_rotation_sigma_deg);
  r->Read("switch_variance", &d.switch_variance);
  r->Read("odometry_from_imu_edges", &o->graph.odometry_from_imu_edges);
  r->Read("imu_odometry_translation_sigma_m", &o->graph.imu_odometry_translation_sigma_m);
  r->Read("imu_odometry_rotation_sigma_rad", &o->graph.imu_odometry_rotation_sigma_rad);
  std::string robust = posegraph::RobustKernelName(o->optimizer.robust);
  r->Read("robust", &robust);
  if (auto kernel = posegraph::RobustKernelFromName(robust); kernel.ok()) {
    o->optimizer.robust = *kernel;
  } else {
    r->Fail("robust", "must be none, switchable or cauchy, got '" + robust + "'");
  }
  r->Read("cauchy_scale", &o->optimizer.cauchy_scale);
  r->Read("max_iterations", &o->optimizer.max_iterations);
  r->Read("keep_loop_closure_edges", &o->keep_loop_closure_edges);
}

void ReadOptimization(core::YamlOptionsReader* r, optimization::VisualInertialOptions* o) {
  r->Read("max_iterations", &o->max_iterations);
  r->Read("iterations_per_round", &o->iterations_per_round);
  r->Read("max_reprojection_error_px", &o->max_reprojection_error_px);
  std::string loss = optimization::RobustLossName(o->loss);
  r->Read("loss", &loss);
  if (const auto parsed = optimization::RobustLossFromName(loss); parsed.ok()) {
    o->loss = *parsed;
  } else {
    r->Fail("loss", parsed.status().message());
  }
  r->Read("loss_scale", &o->loss_scale);
  r->Read("optimize_base_frames", &o->optimize_base_frames);
  std::string linear_solver = optimization::LinearSolverName(o->linear_solver);
  r->Read("linear_solver", &linear_solver);
  if (const auto parsed = optimization::LinearSolverFromName(linear_solver); parsed.ok()) {
    o->linear_solver = *parsed;
  } else {
    r->Fail("linear_solver", parsed.status().message());
  }
  r->Read("num_threads", &o->num_threads);
}

void ReadTriangulation(core::YamlOptionsReader* r, triangulation::TriangulationOptions* o) {
  r->Read("min_observations", &o->min_observations);
  r->Read("max_iterations", &o->max_iterations);
  r->Read("min_ray_angle_deg", &o->min_ray_angle_deg);
}

void ReadSummarization(core::YamlOptionsReader* r, summarization::SummarizationOptions* o) {
  r->Read("keep", &o->keep);
  r->Read("min_per_keyframe", &o->min_per_keyframe);
  std::string score = summarization::SummarizationScoreName(o->score);
  r->Read("score", &score);
  const core::Expected<summarization::SummarizationScore> parsed =
      summarization::SummarizationScoreFromName(score);
  if (parsed.ok()) {
    o->score = *parsed;
  } else {
    r->Fail("score", "must be observations or fewest_descriptors, got '" + score + "'");
  }
  r->Read("partition_size", &o->selection.partition_size);
  r->Read("seconds_per_partition", &o->selection.seconds_per_partition);
  r->Read("exact", &o->selection.exact);
}

}  // namespace

constexpr BuildStep kAllSteps[] = {BuildStep::kKeyframe,       BuildStep::kFilterLandmarks,
                                   BuildStep::kAlign,          BuildStep::kRelax,
                                   BuildStep::kMergeLandmarks, BuildStep::kRetriangulate,
                                   BuildStep::kOptimize,       BuildStep::kSummarize};

const char* BuildStepName(BuildStep step) {
  switch (step) {
    case BuildStep::kKeyframe:
      return "keyframe";
    case BuildStep::kFilterLandmarks:
      return "filter_landmarks";
    case BuildStep::kAlign:
      return "align";
    case BuildStep::kRelax:
      return "relax";
    case BuildStep::kMergeLandmarks:
      return "merge_landmarks";
    case BuildStep::kRetriangulate:
      return "retriangulate";
    case BuildStep::kOptimize:
      return "optimize";
    case BuildStep::kSummarize:
      return "summarize";
  }
  return "unknown";
}

core::Expected<BuildStep> BuildStepFromName(const std::string& name) {
  for (BuildStep step : kAllSteps) {
    if (name == BuildStepName(step)) return step;
  }
  return core::InvalidArgument(
      "expected keyframe, filter_landmarks, align, relax, merge_landmarks, retriangulate, "
      "optimize or summarize, got '" + name + "'");
}

core::Status BuildPipelineOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(keyframe.Validate().WithContext("pipeline: keyframe"));
  LONGMAP_RETURN_IF_ERROR(filter_landmarks.Validate().WithContext("pipeline: filter_landmarks"));
  LONGMAP_RETURN_IF_ERROR(align.Validate().WithContext("pipeline: align"));
  LONGMAP_RETURN_IF_ERROR(relax.Validate().WithContext("pipeline: relax"));
  LONGMAP_RETURN_IF_ERROR(merge_landmarks.Validate().WithContext("pipeline: merge_landmarks"));
  LONGMAP_RETURN_IF_ERROR(retriangulate.Validate().WithContext("pipeline: retriangulate"));
  LONGMAP_RETURN_IF_ERROR(optimize.Validate().WithContext("pipeline: optimize"));
  if (summarize.keep > 0) LONGMAP_RETURN_IF_ERROR(summarize.Validate().WithContext("pipeline: summarize"));
  return core::Status::Ok();
}

void ReadBuildPipelineOptions(core::YamlOptionsReader* reader, BuildPipelineOptions* options) {
  if (reader->Has("steps")) {
    std::vector<std::string> names;
    reader->Read("steps", &names);
    std::vector<BuildStep> steps;
    for (const std::string& name : names) {
      const core::Expected<BuildStep> step = BuildStepFromName(name);
      if (!step.ok()) {
        reader->Fail("steps", step.status().message());
        break;
      }
      steps.push_back(*step);
    }
    options->steps = std::move(steps);
  }
  reader->Read("projection_file", &options->projection_file);
  int64_t id_seed = static_cast<int64_t>(options->id_seed);
  reader->Read("id_seed", &id_seed);
  if (id_seed < 0) reader->Fail("id_seed", "must be >= 0, got " + std::to_string(id_seed));
  options->id_seed = static_cast<uint64_t>(id_seed);
  ReadKeyframing(&reader->Child("keyframe"), &options->keyframe);
  core::YamlOptionsReader& filter = reader->Child("filter_landmarks");
  ReadQuality(&filter, &options->filter_landmarks);
  filter.Read("remove_bad", &options->remove_bad_landmarks);
  ReadAlignment(&reader->Child("align"), &options->align);
  ReadRelaxation(&reader->Child("relax"), &options->relax);
  core::YamlOptionsReader& merge = reader->Child("merge_landmarks");
  merge.Read("max_distance_m", &options->merge_landmarks.max_distance_m);
  ReadQuality(&merge.Child("quality"), &options->merge_landmarks.quality);
  core::YamlOptionsReader& retriangulate = reader->Child("retriangulate");
  ReadTriangulation(&retriangulate, &options->retriangulate);
  ReadQuality(&retriangulate.Child("quality"), &options->retriangulate.quality);
  core::YamlOptionsReader& optimize = reader->Child("optimize");
  ReadOptimization(&optimize, &options->optimize);
  ReadQuality(&optimize.Child("quality"), &options->optimize.quality);
  ReadSummarization(&reader->Child("summarize"), &options->summarize);
}

core::Expected<BuildPipelineOptions> LoadBuildPipelineOptions(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const YAML::Node node, core::LoadYamlFile(path));
  core::YamlOptionsReader reader(node, path);
  BuildPipelineOptions options;
  ReadBuildPipelineOptions(&reader, &options);
  LONGMAP_RETURN_IF_ERROR(reader.Finish());
  LONGMAP_RETURN_IF_ERROR(options.Validate().WithContext(path));
  return options;
}

}  // namespace longmap::build_pipeline
