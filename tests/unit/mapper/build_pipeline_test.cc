#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mapper/build_pipeline/build_pipeline.h"
#include "mapper/synthetic/synthetic_sessions.h"
#include "mapper/join/join.h"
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
