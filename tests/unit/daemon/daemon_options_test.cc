#include "daemon/daemon_options.h"

#include <gtest/gtest.h>

namespace longmap::daemon {
namespace {

TEST(DaemonOptionsTest, ShippedConfigParsesToTheDocumentedDefaults) {
  const auto parsed = LoadDaemonOptions(std::string(LONGMAP_SOURCE_DIR) + "/config/daemon.yaml");
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  const DaemonOptions defaults;
  EXPECT_EQ(parsed->localization.rate_hz, defaults.localization.rate_hz);
  EXPECT_EQ(parsed->queues.frames, defaults.queues.frames);
  EXPECT_EQ(parsed->queues.imu_batch_size, defaults.queues.imu_batch_size);
  EXPECT_EQ(parsed->fusion.min_inliers, defaults.fusion.min_inliers);
  EXPECT_EQ(parsed->fusion.gate_chi2, defaults.fusion.gate_chi2);
  EXPECT_EQ(parsed->fusion.max_consecutive_rejections, defaults.fusion.max_consecutive_rejections);
  EXPECT_EQ(parsed->roudi.wait_timeout_s, defaults.roudi.wait_timeout_s);
  EXPECT_EQ(parsed->topics.pose, "rt/longmap/pose");
  EXPECT_EQ(parsed->topics.odom, "rt/longmap/odom");
  EXPECT_EQ(parsed->topics.status, "rt/longmap/status");
  EXPECT_EQ(parsed->dds.history_depth, 10);
  EXPECT_EQ(parsed->record_poses, "");  // no recording unless asked
  EXPECT_TRUE(parsed->threads.vio.cpus.empty());
  EXPECT_EQ(parsed->localizer.keypoints, defaults.localizer.keypoints);
  EXPECT_EQ(parsed->localizer.max_keypoints, defaults.localizer.max_keypoints);
  EXPECT_EQ(parsed->localizer.min_keypoints, defaults.localizer.min_keypoints);
  EXPECT_EQ(parsed->localizer.localizer.ransac.min_inliers,
            defaults.localizer.localizer.ransac.min_inliers);
  EXPECT_EQ(parsed->vio.use_stereo, defaults.vio.use_stereo);
  EXPECT_EQ(parsed->vio.estimator.landmarks.max_landmarks,
            defaults.vio.estimator.landmarks.max_landmarks);
  EXPECT_TRUE(parsed->vio.estimator.compute_covariance);  // rt/longmap/odom carries it
  // A daemon needs a source: the shipped file leaves it to the robot's config or --replay.
  DaemonOptions with_replay = *parsed;
  with_replay.replay = "/data/session";
  EXPECT_TRUE(with_replay.Validate().ok()) << with_replay.Validate().ToString();
}

TEST(DaemonOptionsTest, ReadsNestedKeysAndResolvesPathsAgainstTheFile) {
  const auto parsed = ParseDaemonOptions(
      "source: sources/live.yaml\n"
      "map: /maps/city.loc\n"
      "record_poses: runs/poses.csv\n"
      "threads:\n"
      "  vio: {cpus: [1], priority: 80}\n"
      "queues: {frames: 2}\n"
      "fusion: {min_inliers: 35, max_tilt_deg: 1.5}\n"
      "localization: {rate_hz: 2.5}\n",
      "/etc/longmap/daemon.yaml");
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_EQ(parsed->source, "/etc/longmap/sources/live.yaml");
  EXPECT_EQ(parsed->map, "/maps/city.loc");
  EXPECT_EQ(parsed->record_poses, "/etc/longmap/runs/poses.csv");
  EXPECT_EQ(parsed->threads.vio.cpus, std::vector<int>{1});
  EXPECT_EQ(parsed->threads.vio.priority, 80);
  EXPECT_EQ(parsed->queues.frames, 2);
  EXPECT_EQ(parsed->fusion.min_inliers, 35);
  EXPECT_EQ(parsed->fusion.max_tilt_deg, 1.5);
  EXPECT_EQ(parsed->localization.rate_hz, 2.5);
  EXPECT_TRUE(parsed->Validate().ok()) << parsed->Validate().ToString();
}

TEST(DaemonOptionsTest, TheLocalizerSectionIsTheEnginesTree) {
  const auto parsed = ParseDaemonOptions(
      "localizer:\n"
      "  keypoints: detected\n"
      "  max_keypoints: 300\n"
      "  detector: {max_features: 350}\n"
      "  ransac: {min_inliers: 15}\n",
      "d.yaml");
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_EQ(parsed->localizer.keypoints, loc::KeypointSource::kDetected);
  EXPECT_EQ(parsed->localizer.max_keypoints, 300);
  EXPECT_EQ(parsed->localizer.detector.max_features, 350);
  EXPECT_EQ(parsed->localizer.localizer.ransac.min_inliers, 15);

  const auto unknown = ParseDaemonOptions("localizer:\n  covisibility:\n    min_frames: 3\n",
                                          "d.yaml");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().message(),
            "d.yaml:3: key 'localizer.covisibility.min_frames' is not a known option");
  // The keys that used to sit under localization: are the engine's now.
  const auto moved = ParseDaemonOptions("localization: {max_keypoints: 400}\n", "d.yaml");
  ASSERT_FALSE(moved.ok());
  EXPECT_EQ(moved.status().message(),
            "d.yaml:1: key 'localization.max_keypoints' is not a known option");
}

TEST(DaemonOptionsTest, ReadsTheVioSectionWithTheEngineReader) {
  const auto parsed = ParseDaemonOptions(
      "vio:\n"
      "  use_stereo: false\n"
      "  frontend: {detector: {max_features: 400}}\n"
      "  estimator: {landmarks: {max_landmarks: 40}}\n"
      "  init: {static_start: {window_s: 0.8}}\n",
      "d.yaml");
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_FALSE(parsed->vio.use_stereo);
  EXPECT_EQ(parsed->vio.frontend.tracker.detector.max_features, 400);
  EXPECT_EQ(parsed->vio.estimator.landmarks.max_landmarks, 40);
  EXPECT_EQ(parsed->vio.init.static_start.window_s, 0.8);
  EXPECT_EQ(parsed->vio.estimator.max_keyframes, vio::VioEstimatorOptions{}.max_keyframes);

  const auto unknown = ParseDaemonOptions(
      "queues: {frames: 4}\nvio:\n  estimator:\n    landmarks: {max_landmarkz: 40}\n", "d.yaml");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().message(),
            "d.yaml:4: key 'vio.estimator.landmarks.max_landmarkz' is not a known option");
  // Read as written, refused by Validate() (longmapd prefixes the config's path).
  auto invalid = ParseDaemonOptions("vio: {estimator: {max_keyframes: 1}}\n", "d.yaml");
  ASSERT_TRUE(invalid.ok()) << invalid.status().ToString();
  invalid->replay = "/data/session";
  EXPECT_EQ(invalid->Validate().message(),
            "vio: OdometryOptions: VioEstimatorOptions: field 'max_keyframes': expected >= 2, got "
            "1.000000");
}

TEST(DaemonOptionsTest, UnknownKeyIsAnErrorNamingFileLineAndKey) {
  const auto parsed = ParseDaemonOptions("fusion:\n  min_inliers: 20\n  min_inlier: 3\n", "d.yaml");
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.status().message(), "d.yaml:3: key 'fusion.min_inlier' is not a known option");
}

TEST(DaemonOptionsTest, IllTypedValueIsAnErrorNamingTheValue) {
  const auto parsed = ParseDaemonOptions("queues:\n  frames: four\n", "d.yaml");
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.status().message(),
            "d.yaml:2: key 'queues.frames' must be an integer, got 'four'");
}

TEST(DaemonOptionsTest, ValidateNamesTheKeyTheRuleAndTheValue) {
  DaemonOptions o;
  o.replay = "/data/session";
  ASSERT_TRUE(o.Validate().ok());

  DaemonOptions bad_priority = o;
  bad_priority.threads.localization.priority = 120;
  EXPECT_EQ(bad_priority.Validate().message(),
            "key 'threads.localization.priority' must be in [0, 99] (0 = SCHED_OTHER), got 120");

  DaemonOptions bad_queue = o;
  bad_queue.queues.frames = 0;
  EXPECT_EQ(bad_queue.Validate().message(), "key 'queues.frames' must be in [1, 16], got 0");

  DaemonOptions bad_inliers = o;
  bad_inliers.fusion.min_inliers = 2;
  EXPECT_EQ(bad_inliers.Validate().message(), "key 'fusion.min_inliers' must be >= 3, got 2");

  DaemonOptions no_source;
  EXPECT_EQ(no_source.Validate().message(),
            "key 'source' must be set (a sensor source config) unless a replay dataset is given, "
            "got ''");

  DaemonOptions bad_keypoints = o;
  bad_keypoints.localizer.min_keypoints = 1;
  EXPECT_EQ(bad_keypoints.Validate().message(),
            "localizer: min_keypoints: must be in [3, max_keypoints = 500], got 1");

  DaemonOptions too_many = o;
  too_many.localizer.max_keypoints = 700;
  EXPECT_EQ(too_many.Validate().message(),
            "key 'localizer.max_keypoints' must be <= 600 (KeyframeFeaturesMsg's capacity), got "
            "700");

  DaemonOptions other_camera = o;
  other_camera.localizer.camera_index = 1;
  EXPECT_EQ(other_camera.Validate().message(),
            "key 'localizer.camera_index' must be 0 (the VIO thread tracks camera 0), got 1");

  DaemonOptions bad_rate = o;
  bad_rate.replay_rate = -1.0;
  EXPECT_EQ(bad_rate.Validate().message(),
            "key 'replay_rate' must be >= 0 (0 = as fast as the pipeline takes it), got -1");

  DaemonOptions bad_loops = o;
  bad_loops.replay_loops = 0;
  EXPECT_EQ(bad_loops.Validate().message(), "key 'replay_loops' must be >= 1 (1 = play once), got 0");
  DaemonOptions loops_without_replay;
  loops_without_replay.source = "sources/sim.yaml";
  loops_without_replay.replay_loops = 3;
  EXPECT_EQ(loops_without_replay.Validate().message(),
            "key 'replay_loops' must be 1 unless a replay dataset is given (a source config sets "
            "replay.loops), got 3");
}

}  // namespace
}  // namespace longmap::daemon
