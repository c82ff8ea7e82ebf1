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
  AteSummary ate;
  ate.frame = "map";
  ate.alignment = "se3";
  ate.poses = 150;
  ate.rmse_m = 0.04;
  r.ate_map = ate;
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
  EXPECT_EQ(j["ate"]["rmse_m"], 0.04);
  EXPECT_EQ(j["ate"]["frame"], "map");
  EXPECT_TRUE(j["ate_odom"].is_null());
  EXPECT_EQ(j["exit_reason"], "end_of_replay");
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
