#pragma once

// `longmap build`: many single-session maps -> one consistent multi-session map, in the paper's
// order (DESIGN.md, maplab's multi-session workflow):
//   join -> keyframe -> filter_landmarks -> align -> relax -> merge_landmarks -> retriangulate
//   -> optimize -> filter_landmarks -> summarize (when summarize.keep > 0)
// The list of steps after the join is configurable (pipeline yaml, `steps:`), each step with its
// options struct; config/mapper/pipeline.yaml holds the defaults and documents every key. The
// pipeline only orchestrates: every step is a library function of mapper/.
//
// What passes between steps besides the map: the descriptor projection (read from
// `projection_file`, or learned once from the map's tracks when the first step needs it), and the
// landmark matches of the last relax, which merge_landmarks uses instead of detecting again (the
// poses relax corrected only make the merge's distance gate tighter; without a relax before it,
// merge_landmarks runs its own detection).

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mapper/alignment/mission_alignment.h"
#include "mapper/keyframing/keyframing.h"
#include "mapper/landmark_merging/landmark_merging.h"
#include "mapper/landmark_quality/landmark_quality.h"
#include "mapper/loop_closure/relaxation.h"
#include "mapper/optimization/visual_inertial_optimizer.h"
#include "mapper/summarization/landmark_summarization.h"
#include "mapper/triangulation/triangulation.h"
#include "shared/core/progress.h"
#include "shared/core/status.h"
#include "shared/core/yaml_options.h"
#include "shared/map/map.h"

namespace longmap::build_pipeline {

enum class BuildStep {
  kKeyframe,
  kFilterLandmarks,
  kAlign,
  kRelax,
  kMergeLandmarks,
  kRetriangulate,
  kOptimize,
  kSummarize
};
// The step's name as the yaml and the report spell it: "keyframe", "filter_landmarks", ...
const char* BuildStepName(BuildStep step);
// The step named so; else InvalidArgument "expected keyframe, filter_landmarks, align, relax,
// merge_landmarks, retriangulate, optimize or summarize, got '<name>'".
core::Expected<BuildStep> BuildStepFromName(const std::string& name);

struct BuildPipelineOptions {
  std::vector<BuildStep> steps = {BuildStep::kKeyframe,       BuildStep::kFilterLandmarks,
                                  BuildStep::kAlign,          BuildStep::kRelax,
                                  BuildStep::kMergeLandmarks, BuildStep::kRetriangulate,
                                  BuildStep::kOptimize,       BuildStep::kFilterLandmarks,
                                  BuildStep::kSummarize};
  std::string projection_file;  // descriptor projection; empty: learned from the map's tracks
  uint64_t id_seed = 0;         // ids of new edges; 0: from entropy
  // maplab's rules alone (kf_min_landmark_observations 0): the landmark-support rule keeps about
  // three times their vertices on a 20 Hz ingested session (371 against 113 of 1183, keyframing.h),
  // and the full-batch solve's time per iteration grows with them.
  keyframing::KeyframingOptions keyframe = [] {
    keyframing::KeyframingOptions o;
    o.kf_min_landmark_observations = 0;
    return o;
  }();
  landmark_quality::LandmarkQualityOptions filter_landmarks;
  bool remove_bad_landmarks = false;  // filter_landmarks deletes bad landmarks instead of marking
  alignment::MissionAlignmentOptions align;
  loop_closure::RelaxationOptions relax;
  landmark_merging::LandmarkMergingOptions merge_landmarks;
  triangulation::TriangulationOptions retriangulate;
  optimization::VisualInertialOptions optimize;
  summarization::SummarizationOptions summarize;  // keep = 0: the step is skipped

  core::Status Validate() const;
};

// Reads the keys of config/mapper/pipeline.yaml into *options (absent keys keep their values).
void ReadBuildPipelineOptions(core::YamlOptionsReader* reader, BuildPipelineOptions* options);
// Defaults, overridden by the file; unknown or ill-typed keys are errors naming file, line, key.
core::Expected<BuildPipelineOptions> LoadBuildPipelineOptions(const std::string& path);

struct StepReport {
  std::string name;
  double seconds = 0.0;
  std::string summary;  // one human-readable line
  bool skipped = false;
};

struct BuildReport {
  int missions = 0;
  int aligned_missions = 0;  // with a known base frame at the end
  std::vector<map::MissionId> unaligned_missions;
  int64_t vertices = 0;
  int64_t landmarks = 0;
  int64_t merged_landmarks = 0;  // absorbed by merges, over all merge steps
  int64_t loop_edges = 0;        // loop-closure edges in the final map
  double seconds = 0.0;
  std::vector<StepReport> steps;
  // Vertex T_G_I against T_W_I_ground_truth, one SE3 (Umeyama) alignment for all anchored
  // missions together; set when at least 3 such vertices have ground truth.
  std::optional<double> ate_rmse_m;
  double ground_truth_distance_m = 0.0;  // summed per-mission path length at those vertices
  int64_t ate_vertices = 0;
};

// Makes the progress reporter of one part of a step. `options` holds its label, "<step>: <what is
// counted>" ("join: maps", "optimize: iterations", ...), and its total when known; the pipeline
// hands the reporter to the step and destroys it (so finishes it) when that part ends.
using StepProgressFactory =
    std::function<std::unique_ptr<core::ProgressReporter>(const core::ProgressOptions& options)>;

// Joins `maps` (in order) and runs the steps on the result, which is returned in *out. Fails on
// invalid options, an id collision in the join, or a step that fails (the message names the
// step); a mission that cannot be aligned is reported, not an error. With `progress`, every step
// (the join included) reports through a reporter of its own; without, the run is silent.
core::Expected<BuildReport> RunBuildPipeline(std::vector<map::Map> maps,
                                             const BuildPipelineOptions& options, map::Map* out,
                                             const StepProgressFactory& progress = nullptr);

// The ATE fields of BuildReport for `map` (evaluation only: reads the ground truth).
void EvaluateVertexAte(const map::Map& map, BuildReport* report);

}  // namespace longmap::build_pipeline
