#include "daemon/daemon_report.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "shared/core/atomic_file.h"

namespace longmap::daemon {
namespace {

TEST(DaemonReportTest, JsonHasTheIssueKeysWithTheirValues) {
  DaemonReport r;
  r.frames_in = 200;
  r.frames_processed = 198;
  r.frames_dropped = 2;
  r.poses_published = 190;
  r.poses_after_first_localization = 160;
  r.poses_localized = 152;
  r.latency = Summarize({4.0, 5.0, 6.0, 30.0});
  r.vio = Summarize({3.0});
  PoseRecordSummary record;
  record.path = "/runs/poses.csv";
  record.odom_path = "/runs/poses.odom.csv";
  record.map_poses = 160;
  record.odom_poses = 190;
  r.pose_record = record;
  r.replay_loops = 3;
  r.exit_reason = "end_of_replay";
  const nlohmann::json j = ToJson(r);
  EXPECT_EQ(j["frames_in"], 200);
  EXPECT_EQ(j["frames_processed"], 198);
  EXPECT_EQ(j["frames_dropped"], 2);
  EXPECT_EQ(j["poses_published"], 190);
  EXPECT_DOUBLE_EQ(j["localized_fraction"].get<double>(), 152.0 / 160.0);
  EXPECT_EQ(j["latency_ms"]["p50"], 5.0);
  EXPECT_EQ(j["latency_ms"]["p99"], 30.0);
  EXPECT_EQ(j["latency_ms"]["max"], 30.0);
  for (const char* stage : {"driver_to_vio", "vio", "output", "localization_query"}) {
    EXPECT_TRUE(j["stages"].contains(stage)) << stage;
  }
  EXPECT_EQ(j["stages"]["vio"]["p50"], 3.0);
  // No accuracy in the daemon's report: scoring is eval-traj's, on the recorded poses.
  EXPECT_FALSE(j.contains("ate"));
  EXPECT_FALSE(j.contains("ate_odom"));
  EXPECT_EQ(j["pose_record"]["path"], "/runs/poses.csv");
  EXPECT_EQ(j["pose_record"]["odom_path"], "/runs/poses.odom.csv");
  EXPECT_EQ(j["pose_record"]["map_poses"], 160);
  EXPECT_EQ(j["pose_record"]["odom_poses"], 190);
  EXPECT_EQ(j["pose_record"]["dropped"], 0);
  EXPECT_EQ(j["pose_record"]["error"], "");
  EXPECT_EQ(j["replay"]["loops"], 3);
  EXPECT_EQ(j["exit_reason"], "end_of_replay");
}

TEST(DaemonReportTest, WithoutRecordingThePoseRecordIsNull) {
  EXPECT_TRUE(ToJson(DaemonReport{})["pose_record"].is_null());
}

TEST(DaemonReportTest, NeverLocalizedIsZeroNotNan) {
  DaemonReport r;
  r.poses_published = 10;
  EXPECT_EQ(r.localized_fraction(), 0.0);
}

TEST(DaemonReportTest, WrittenAtomicallyAndReadsBack) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("daemon_report_test_" + std::to_string(getpid()) + ".json"))
                               .string();
  DaemonReport r;
  r.frames_in = 3;
  ASSERT_TRUE(WriteReport(path, r).ok());
  const auto text = core::ReadFileToString(path);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(nlohmann::json::parse(*text)["frames_in"], 3);
  std::filesystem::remove(path);
  EXPECT_FALSE(WriteReport("/nonexistent_dir/report.json", r).ok());
}

}  // namespace
}  // namespace longmap::daemon
