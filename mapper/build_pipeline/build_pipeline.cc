#include "mapper/build_pipeline/build_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <utility>

#include "mapper/join/join.h"
#include "shared/core/log.h"
#include "shared/eval/alignment.h"
#include "shared/eval/ate.h"

namespace longmap::build_pipeline {
namespace {

std::string Format(const char* format, auto... args) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), format, args...);
  return buffer;
}

// State that passes between steps (see the header).
struct PipelineState {
  map::Map* map = nullptr;
  const BuildPipelineOptions* options = nullptr;
  const StepProgressFactory* progress = nullptr;
  map::IdGenerator ids{1};
  std::unique_ptr<loc::DescriptorProjection> projection;
  std::vector<loop_closure::LandmarkMatch> relax_matches;
  bool have_relax_matches = false;
  BuildReport* report = nullptr;

  core::Expected<const loc::DescriptorProjection*> Projection() {
    if (projection == nullptr) {
      LONGMAP_ASSIGN_OR_RETURN(loc::DescriptorProjection p,
                               loop_closure::LoadOrTrainProjection(*map, options->projection_file));
      projection = std::make_unique<loc::DescriptorProjection>(std::move(p));
    }
    return projection.get();
  }

  // A reporter for one part of a step (null without a factory); it finishes when destroyed.
  std::unique_ptr<core::ProgressReporter> Progress(BuildStep step, const std::string& what,
                                                   int64_t total = 0) const {
    if (progress == nullptr || !*progress) return nullptr;
    core::ProgressOptions o;
    o.label = std::string(BuildStepName(step)) + ": " + what;
    o.total = total;
    return (*progress)(o);
  }
};

// Runs one step; *summary gets its one-line result, *skipped whether it had nothing to do.
core::Status RunStep(BuildStep step, PipelineState* state, std::string* summary, bool* skipped) {
  map::Map* map = state->map;
  const BuildPipelineOptions& options = *state->options;
  const auto num_landmarks = static_cast<int64_t>(map->num_landmarks());
  *skipped = false;
  switch (step) {
    case BuildStep::kKeyframe: {
      const auto progress = state->Progress(step, "vertices merged");
      LONGMAP_ASSIGN_OR_RETURN(const keyframing::KeyframingResult r,
                               keyframing::KeyframeMap(map, options.keyframe, progress.get()));
      *summary = Format("%ld -> %ld vertices", static_cast<long>(r.vertices_before),
                        static_cast<long>(r.vertices_after));
      break;
    }
    case BuildStep::kFilterLandmarks: {
      const auto progress = state->Progress(step, "landmarks", num_landmarks);
      LONGMAP_ASSIGN_OR_RETURN(
          const landmark_quality::LandmarkQualityResult r,
          landmark_quality::UpdateLandmarkQuality(map, options.filter_landmarks,
                                                  options.remove_bad_landmarks, progress.get()));
      *summary = Format("%ld good, %ld bad, %ld removed", static_cast<long>(r.good),
                        static_cast<long>(r.bad), static_cast<long>(r.removed));
      break;
    }
    case BuildStep::kAlign: {
      LONGMAP_ASSIGN_OR_RETURN(const loc::DescriptorProjection* projection, state->Projection());
      const auto progress = state->Progress(step, "frames localized");
      LONGMAP_ASSIGN_OR_RETURN(
          const alignment::MissionAlignmentReport r,
          alignment::AlignMissions(map, options.align, projection, progress.get()));
      *summary = Format("%zu aligned, %zu already known, %zu unaligned", r.aligned.size(),
                        r.known_before.size(), r.unaligned.size());
      break;
    }
    case BuildStep::kRelax: {
      LONGMAP_ASSIGN_OR_RETURN(const loc::DescriptorProjection* projection, state->Projection());
      const auto progress = state->Progress(step, "frames queried");
      LONGMAP_ASSIGN_OR_RETURN(
          loop_closure::RelaxationReport r,
          loop_closure::RelaxMap(map, options.relax, &state->ids, projection, progress.get()));
      state->relax_matches = std::move(r.detection.landmark_matches);
      state->have_relax_matches = true;
      *summary = Format(
          "%d loop edges added (%d in the graph, %zu switched off), largest correction %.3f m",
          r.loop_edges_added, r.loop_edges_total, r.solve.loops_switched_off,
          r.max_vertex_correction_m);
      break;
    }
    case BuildStep::kMergeLandmarks: {
      if (!state->have_relax_matches) {
        LONGMAP_ASSIGN_OR_RETURN(const loc::DescriptorProjection* projection, state->Projection());
        const auto progress = state->Progress(step, "frames queried");
        LONGMAP_ASSIGN_OR_RETURN(loop_closure::LoopDetectionResult detection,
                                 loop_closure::DetectLoopClosures(*map, options.relax.detection,
                                                                  projection, progress.get()));
        state->relax_matches = std::move(detection.landmark_matches);
      }
      const auto progress = state->Progress(step, "landmark groups");
      LONGMAP_ASSIGN_OR_RETURN(const landmark_merging::LandmarkMergingReport r,
                               landmark_merging::MergeLandmarks(map, state->relax_matches,
                                                                options.merge_landmarks,
                                                                progress.get()));
      // The matched ids are gone now; a later merge detects again.
      state->relax_matches.clear();
      state->have_relax_matches = false;
      state->report->merged_landmarks += r.landmarks_merged;
      *summary = Format(
          "%ld landmarks merged into %ld (%ld across missions), %ld matches rejected by distance",
          static_cast<long>(r.landmarks_merged), static_cast<long>(r.groups),
          static_cast<long>(r.across_missions), static_cast<long>(r.rejected_distance));
      break;
    }
    case BuildStep::kRetriangulate: {
      const auto progress = state->Progress(step, "landmarks", num_landmarks);
      LONGMAP_ASSIGN_OR_RETURN(
          const triangulation::RetriangulationResult r,
          triangulation::RetriangulateLandmarks(map, options.retriangulate, progress.get()));
      *summary = Format("%ld triangulated, %ld failed, %ld good, mean reprojection %.2f px",
                        static_cast<long>(r.triangulated), static_cast<long>(r.failed),
                        static_cast<long>(r.good), r.mean_reprojection_error_px);
      break;
    }
    case BuildStep::kOptimize: {
      const auto progress = state->Progress(step, "iterations", options.optimize.max_iterations);
      LONGMAP_ASSIGN_OR_RETURN(
          const optimization::OptimizationReport r,
          optimization::OptimizeVisualInertial(map, options.optimize, progress.get()));
      *summary = Format("%d missions, %d iterations, cost %.4g -> %.4g, %ld observations rejected",
                        r.missions, r.iterations, r.initial_cost, r.final_cost,
                        static_cast<long>(r.rejected_observations));
      break;
    }
    case BuildStep::kSummarize: {
      if (options.summarize.keep <= 0) {
        *skipped = true;
        *summary = "skipped (summarize.keep is 0)";
        break;
      }
      const auto progress = state->Progress(
          step, "landmarks removed", std::max<int64_t>(0, num_landmarks - options.summarize.keep));
      LONGMAP_ASSIGN_OR_RETURN(
          const summarization::SummarizationReport r,
          summarization::SummarizeLandmarks(map, options.summarize, progress.get()));
      *summary = Format("%ld of %ld landmarks kept", static_cast<long>(r.kept),
                        static_cast<long>(r.landmarks_before));
      break;
    }
  }
  return core::Status::Ok();
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void EvaluateVertexAte(const map::Map& map, BuildReport* report) {
  std::vector<Eigen::Vector3d> estimated, truth;
  double distance_m = 0.0;
  for (const map::MissionId& mission : map.mission_ids()) {
    if (!map.mission(mission).base_frame_known && map.num_missions() > 1) continue;
    const map::Vertex* previous = nullptr;
    for (const map::VertexId& id : map.MissionVertices(mission)) {
      const map::Vertex& v = map.vertex(id);
      if (!v.T_W_I_ground_truth.has_value()) continue;
      estimated.push_back(map.T_G_I(id).t());
      truth.push_back(v.T_W_I_ground_truth->t());
      if (previous != nullptr) distance_m += (v.T_W_I_ground_truth->t() - previous->T_W_I_ground_truth->t()).norm();
      previous = &v;
    }
  }
  report->ate_vertices = static_cast<int64_t>(estimated.size());
  report->ground_truth_distance_m = distance_m;
  report->ate_rmse_m.reset();
  if (estimated.size() < 3) return;
  auto alignment = eval::AlignUmeyama(estimated, truth, /*with_scale=*/false);
  if (!alignment.ok()) return;  // degenerate (collinear) trajectories have no ATE
  for (Eigen::Vector3d& p : estimated) p = *alignment * p;
  report->ate_rmse_m = eval::ComputeAte(truth, estimated).stats_m.rmse;
}

core::Expected<BuildReport> RunBuildPipeline(std::vector<map::Map> maps,
                                             const BuildPipelineOptions& options, map::Map* out,
                                             const StepProgressFactory& progress) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  if (maps.empty()) return core::InvalidArgument("pipeline: no input map");
  const auto start = std::chrono::steady_clock::now();
  BuildReport report;
  map::Map map = std::move(maps.front());
  {
    const auto join_start = std::chrono::steady_clock::now();
    const size_t num_maps = maps.size();
    std::unique_ptr<core::ProgressReporter> join_progress;
    if (progress) {
      join_progress = progress({.label = "join: maps", .total = static_cast<int64_t>(num_maps)});
    }
    if (join_progress != nullptr) join_progress->Add();  // the first map is the base
    for (size_t i = 1; i < maps.size(); ++i) {
      LONGMAP_RETURN_IF_ERROR(join::JoinMaps(std::move(maps[i]), &map).WithContext(
          "pipeline: join: map " + std::to_string(i + 1)));
      if (join_progress != nullptr) join_progress->Add();
    }
    join_progress.reset();
    maps.clear();
    report.steps.push_back({"join", SecondsSince(join_start),
                            Format("%zu maps, %zu missions", num_maps, map.num_missions()), false});
  }

  PipelineState state;
  state.map = &map;
  state.options = &options;
  state.progress = &progress;
  state.ids = options.id_seed == 0 ? map::IdGenerator::FromEntropy() : map::IdGenerator(options.id_seed);
  state.report = &report;
  for (const BuildStep build_step : options.steps) {
    const std::string name = BuildStepName(build_step);
    const auto step_start = std::chrono::steady_clock::now();
    StepReport step;
    step.name = name;
    const core::Status status = RunStep(build_step, &state, &step.summary, &step.skipped);
    if (!status.ok()) return status.WithContext("pipeline: step '" + name + "'");
    step.seconds = SecondsSince(step_start);
    LONGMAP_LOG_INFO("build: {} ({:.2f} s): {}", name, step.seconds, step.summary);
    report.steps.push_back(std::move(step));
  }

  report.missions = static_cast<int>(map.num_missions());
  for (const map::MissionId& id : map.mission_ids()) {
    if (map.mission(id).base_frame_known) {
      ++report.aligned_missions;
    } else {
      report.unaligned_missions.push_back(id);
    }
  }
  report.vertices = static_cast<int64_t>(map.num_vertices());
  report.landmarks = static_cast<int64_t>(map.num_landmarks());
  for (const auto& [id, edge] : map.edges()) report.loop_edges += edge.type() == map::EdgeType::kLoopClosure ? 1 : 0;
  EvaluateVertexAte(map, &report);
  report.seconds = SecondsSince(start);
  *out = std::move(map);
  return report;
}

}  // namespace longmap::build_pipeline
