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
