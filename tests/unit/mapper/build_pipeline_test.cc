#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mapper/build_pipeline/build_pipeline.h"
#include "mapper/join/join.h"
#include "mapper/synthetic/synthetic_sessions.h"
#include "mapper/synthetic/synthetic_vi_map.h"
#include "shared/core/time.h"
#include "shared/map/consistency.h"

namespace longmap::build_pipeline {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(BuildPipelineOptionsTest, TheShippedPipelineFileHoldsTheDefaults) {
  auto loaded = LoadBuildPipelineOptions(LONGMAP_SOURCE_DIR "/config/mapper/pipeline.yaml");
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  const BuildPipelineOptions defaults;
  EXPECT_EQ(loaded->steps, defaults.steps);
  EXPECT_EQ(loaded->keyframe.kf_distance_m, defaults.keyframe.kf_distance_m);
  EXPECT_EQ(loaded->align.ransac.max_iterations, defaults.align.ransac.max_iterations);
  EXPECT_EQ(loaded->align.ransac.yaw_only, defaults.align.ransac.yaw_only);
  EXPECT_EQ(loaded->relax.detection.min_time_separation_s, defaults.relax.detection.min_time_separation_s);
  EXPECT_EQ(loaded->relax.detection.switch_variance, defaults.relax.detection.switch_variance);
  EXPECT_EQ(loaded->relax.optimizer.robust, posegraph::RobustKernel::kSwitchable);
  EXPECT_EQ(loaded->merge_landmarks.max_distance_m, defaults.merge_landmarks.max_distance_m);
  EXPECT_EQ(loaded->optimize.max_iterations, defaults.optimize.max_iterations);
  EXPECT_EQ(loaded->optimize.loss, defaults.optimize.loss);
  EXPECT_EQ(loaded->optimize.linear_solver, defaults.optimize.linear_solver);
  EXPECT_EQ(loaded->summarize.keep, 0);
}

TEST(BuildPipelineOptionsTest, UnknownKeysAndStepsAreErrors) {
  const std::string typo = WriteTemp("typo.yaml", "steps: [align]\nalign:\n  yaw_onyl: false\n");
  auto loaded = LoadBuildPipelineOptions(typo);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.status().message().find("align.yaw_onyl"), std::string::npos) << loaded.status().ToString();
  EXPECT_NE(loaded.status().message().find(typo), std::string::npos);

  const std::string step = WriteTemp("step.yaml", "steps: [align, relaxx]\n");
  loaded = LoadBuildPipelineOptions(step);
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().message(),
            step + ":1: key 'steps' expected keyframe, filter_landmarks, align, relax, "
                   "merge_landmarks, retriangulate, optimize or summarize, got 'relaxx'");

  const std::string loss = WriteTemp("loss.yaml", "optimize:\n  loss: tukey\n");
  loaded = LoadBuildPipelineOptions(loss);
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().message(),
            loss + ":2: key 'optimize.loss' expected cauchy, huber or none, got 'tukey'");
  const std::string solver = WriteTemp("solver.yaml", "optimize:\n  linear_solver: dense\n");
  loaded = LoadBuildPipelineOptions(solver);
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().message(), solver + ":2: key 'optimize.linear_solver' expected auto, "
                                                "sparse_schur or iterative_schur, got 'dense'");

  const std::string robust = WriteTemp("robust.yaml", "relax:\n  robust: huber\n");
  loaded = LoadBuildPipelineOptions(robust);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.status().message().find("must be none, switchable or cauchy, got 'huber'"), std::string::npos)
      << loaded.status().ToString();
}

// Three drifting sessions of one world, each its own map (as `longmap ingest` writes them): two
// overlap the first, the last revisits its own start.
std::vector<map::Map> SessionMaps(std::vector<synthetic::SyntheticSessions>* truth) {
  const std::vector<synthetic::SyntheticSessionSpec> specs = {{0.0, 0.6, 0.0, {0, 0, 0}},
                                                   {0.3, 0.6, 1.2, {3.0, -2.0, 0.0}},
                                                   {0.5, 1.25, -0.8, {-4.0, 1.0, 0.1}}};
  std::vector<map::Map> maps;
  for (size_t k = 0; k < specs.size(); ++k) {
    synthetic::SyntheticSessionsOptions options;
    options.sessions = {specs[k]};
    options.step_translation_sigma_m = 0.003;
    options.step_rotation_sigma_rad = 0.001;
    options.step_yaw_bias_rad = 0.0004 * (k % 2 == 0 ? 1.0 : -1.0);
    options.seed = 41;  // the same world in every session (the world is drawn first)
    map::IdGenerator ids(100 + k);
    auto sessions = synthetic::BuildSyntheticSessions(options, &ids);
    LONGMAP_CHECK(sessions.ok(), sessions.status().ToString());
    maps.push_back(sessions->map);
    truth->push_back(std::move(sessions).value());
  }
  return maps;
}

TEST(BuildPipelineTest, ReducesTheVertexAteOfDriftingSessions) {
  std::vector<synthetic::SyntheticSessions> truth;
  std::vector<map::Map> maps = SessionMaps(&truth);

  // Reference: the sessions at their true base frames, so that only their drift is in the ATE.
  map::Map reference;
  for (const synthetic::SyntheticSessions& s : truth) {
    map::Map copy = s.map;
    for (const map::MissionId& m : s.missions) {
      copy.MutableMission(m).T_G_M = s.true_T_W_M.at(m);
      copy.MutableMission(m).base_frame_known = true;
    }
    ASSERT_TRUE(join::JoinMaps(std::move(copy), &reference).ok());
  }
  BuildReport drift_only;
  EvaluateVertexAte(reference, &drift_only);
  ASSERT_TRUE(drift_only.ate_rmse_m.has_value());

  BuildPipelineOptions options;
  options.steps = {BuildStep::kKeyframe,       BuildStep::kFilterLandmarks, BuildStep::kAlign,
                   BuildStep::kRelax,          BuildStep::kMergeLandmarks,  BuildStep::kRetriangulate,
                   BuildStep::kFilterLandmarks};  // no IMU edges in these maps: no optimize
  options.id_seed = 5;
  map::Map built;
  auto report = RunBuildPipeline(std::move(maps), options, &built);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(report->missions, 3);
  EXPECT_EQ(report->aligned_missions, 3);
  EXPECT_TRUE(report->unaligned_missions.empty());
  EXPECT_GT(report->loop_edges, 20);
  EXPECT_GT(report->merged_landmarks, 100);
  ASSERT_EQ(report->steps.size(), options.steps.size() + 1);
  EXPECT_EQ(report->steps.front().name, "join");
  for (size_t i = 0; i < options.steps.size(); ++i) {
    EXPECT_EQ(report->steps[i + 1].name, BuildStepName(options.steps[i]));
  }
  ASSERT_TRUE(report->ate_rmse_m.has_value());
  std::printf("vertex ATE: %.3f m from drift alone (true base frames), %.3f m after the pipeline, over %.0f m\n",
              *drift_only.ate_rmse_m, *report->ate_rmse_m, report->ground_truth_distance_m);
  EXPECT_LT(*report->ate_rmse_m, 0.5 * *drift_only.ate_rmse_m);
  EXPECT_EQ(report->vertices, static_cast<int64_t>(built.num_vertices()));
  EXPECT_TRUE(map::CheckConsistency(built).ok()) << map::CheckConsistency(built).ToString();
}

// A StepProgressFactory whose reporters print every update (no interval, not a terminal, a clock
// that stands still) into a stream of their own, so a test reads what each step reported.
class RecordingProgress {
 public:
  StepProgressFactory Factory() {
    return [this](const core::ProgressOptions& options) {
      core::ProgressOptions every = options;
      every.line_interval_s = 0.0;
      reporters_.push_back({options.label, options.total, std::make_unique<std::ostringstream>()});
      return std::make_unique<core::ProgressReporter>(every, reporters_.back().out.get(),
                                                      /*terminal=*/false, &clock_);
    };
  }

  struct Reported {
    bool made = false;
    int64_t total = 0;
    int updates = 0;     // lines printed before the final one
    int64_t done = -1;   // the count of the final line, "<label>: <done> in ..."
  };
  // The reporter labelled `label` (the first one: a step that runs twice has two).
  Reported Of(const std::string& label) const {
    Reported r;
    for (const Reporter& reporter : reporters_) {
      if (reporter.label != label) continue;
      r.made = true;
      r.total = reporter.total;
      std::istringstream lines(reporter.out->str());
      std::string line, last;
      while (std::getline(lines, line)) {
        if (!last.empty()) ++r.updates;
        last = line;
      }
      long long done = -1;
      if (last.rfind(label + ": ", 0) == 0) {
        std::sscanf(last.c_str() + label.size() + 2, "%lld in", &done);
      }
      r.done = done;
      return r;
    }
    return r;
  }

 private:
  struct Reporter {
    std::string label;
    int64_t total;
    std::unique_ptr<std::ostringstream> out;
  };
  core::ManualClock clock_{0};
  std::vector<Reporter> reporters_;
};

TEST(BuildPipelineTest, EveryStepReportsProgress) {
  std::vector<synthetic::SyntheticSessions> truth;
  std::vector<map::Map> maps = SessionMaps(&truth);
  BuildPipelineOptions options;
  // merge_landmarks twice: after relax it merges relax's matches, then it detects its own.
  options.steps = {BuildStep::kKeyframe,       BuildStep::kFilterLandmarks,
                   BuildStep::kAlign,          BuildStep::kRelax,
                   BuildStep::kMergeLandmarks, BuildStep::kMergeLandmarks,
                   BuildStep::kRetriangulate,  BuildStep::kSummarize};
  options.summarize.keep = 800;
  options.summarize.min_per_keyframe = 10;
  options.id_seed = 5;
  RecordingProgress recording;
  map::Map built;
  const auto report = RunBuildPipeline(std::move(maps), options, &built, recording.Factory());
  ASSERT_TRUE(report.ok()) << report.status().ToString();

  for (const char* label :
       {"join: maps", "keyframe: vertices merged", "filter_landmarks: landmarks",
        "align: frames localized", "relax: frames queried", "merge_landmarks: landmark groups",
        "merge_landmarks: frames queried", "retriangulate: landmarks",
        "summarize: landmarks removed"}) {
    const RecordingProgress::Reported r = recording.Of(label);
    ASSERT_TRUE(r.made) << label;
    EXPECT_GT(r.done, 0) << label;
    EXPECT_GT(r.updates, 0) << label;  // it reported while running, not only at its end
  }
  EXPECT_EQ(recording.Of("join: maps").done, 3);
  // Steps that visit every landmark count them all.
  for (const char* label : {"filter_landmarks: landmarks", "retriangulate: landmarks"}) {
    EXPECT_EQ(recording.Of(label).done, recording.Of(label).total) << label;
  }
  // Summarize counts what it removes: the landmarks before it less those it kept.
  long kept = 0, before = 0;
  ASSERT_EQ(std::sscanf(report->steps.back().summary.c_str(), "%ld of %ld landmarks kept", &kept,
                        &before),
            2)
      << report->steps.back().summary;
  EXPECT_EQ(kept, 800);
  EXPECT_EQ(recording.Of("summarize: landmarks removed").done, before - kept);
}

TEST(BuildPipelineTest, OptimizeReportsEveryIteration) {
  synthetic::SyntheticViMapOptions map_options;
  map_options.keyframes = 60;
  map_options.landmarks = 1500;
  map_options.observations = 120 * map_options.keyframes;
  map_options.position_noise_m = 0.1;
  map_options.rotation_noise_rad = 0.02;
  map_options.seed = 7;
  map::IdGenerator ids(1);
  auto synthetic = synthetic::BuildSyntheticViMap(map_options, &ids);
  ASSERT_TRUE(synthetic.ok()) << synthetic.status().ToString();
  std::vector<map::Map> maps;
  maps.push_back(std::move(synthetic->map));
  BuildPipelineOptions options;
  options.steps = {BuildStep::kOptimize};
  options.optimize.max_iterations = 6;
  options.optimize.iterations_per_round = 3;
  options.optimize.num_threads = 2;
  RecordingProgress recording;
  map::Map built;
  const auto report = RunBuildPipeline(std::move(maps), options, &built, recording.Factory());
  ASSERT_TRUE(report.ok()) << report.status().ToString();

  const RecordingProgress::Reported r = recording.Of("optimize: iterations");
  ASSERT_TRUE(r.made);
  EXPECT_EQ(r.total, 6);
  EXPECT_GT(r.updates, 0);
  // The reporter ends at the report's iteration count: every LM iteration of every round.
  int missions = 0, iterations = 0;
  ASSERT_EQ(std::sscanf(report->steps.back().summary.c_str(), "%d missions, %d iterations",
                        &missions, &iterations),
            2)
      << report->steps.back().summary;
  EXPECT_GT(iterations, 0);
  EXPECT_EQ(r.done, iterations);
}

TEST(BuildPipelineTest, AFailingStepIsNamed) {
  std::vector<synthetic::SyntheticSessions> truth;
  std::vector<map::Map> maps = SessionMaps(&truth);
  BuildPipelineOptions options;
  options.steps = {BuildStep::kOptimize};  // the synthetic maps have no IMU edges
  map::Map built;
  auto report = RunBuildPipeline(std::move(maps), options, &built);
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.status().message().rfind("pipeline: step 'optimize': ", 0), 0u) << report.status().ToString();
}

}  // namespace
}  // namespace longmap::build_pipeline
