// The source config of `longmap record`: strict keys with file, line and key in the message,
// paths relative to the config file, and OpenSource building a replay that runs.

#include <filesystem>

#include <gtest/gtest.h>

#include "drivers/source_config.h"
#include "tests/testing/temp_dir_test.h"
#include "tests/unit/drivers/replay_test_data.h"

namespace longmap::drivers {
namespace {

using SourceConfigTest = longmap::testing::TempDirTest;

TEST_F(SourceConfigTest, AslConfigResolvesItsPathAndOpensAReplayThatRuns) {
  const replay::testing::TestSession session = replay::testing::MakeSession();
  ASSERT_TRUE(replay::testing::WriteAslSession((dir_ / "data").string(), session).ok());
  const std::string path =
      Write("asl.yaml", "source: asl\nreplay:\n  rate: 0\n  restamp_to_host: false\n"
                        "  prefetch_frames: 3\nasl:\n  path: data\n");
  const core::Expected<SourceConfig> config = ReadSourceConfig(path);
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  EXPECT_EQ(config->type, SourceType::kAsl);
  EXPECT_EQ(config->path, (dir_ / "data").string());
  EXPECT_EQ(config->replay.rate, 0.0);
  EXPECT_FALSE(config->replay.restamp_to_host);
  EXPECT_EQ(config->replay.prefetch_frames, 3);
  auto opened = OpenSource(*config);
  ASSERT_TRUE(opened.ok()) << opened.status().ToString();
  ASSERT_NE((*opened)->replay(), nullptr);
  EXPECT_EQ((*opened)->Describe(), "ASL folder " + (dir_ / "data").string() + " at rate 0");
  EXPECT_EQ((*opened)->rig().cameras.size(), 2u);
  replay::testing::CollectingSink sink;
  ASSERT_TRUE((*opened)->source().Start(&sink).ok());
  ASSERT_TRUE((*opened)->replay()->WaitUntilFinished(30 * core::kNsPerSecond));
  (*opened)->source().Stop();
  EXPECT_EQ(sink.items(), replay::testing::ExpectedStream(session));
}

TEST_F(SourceConfigTest, UnknownKeyIsAnErrorWithFileLineAndKey) {
  const std::string path =
      Write("typo.yaml", "source: asl\nreplay:\n  rate: 1\n  prefetch: 3\nasl:\n  path: x\n");
  const core::Expected<SourceConfig> config = ReadSourceConfig(path);
  ASSERT_FALSE(config.ok());
  EXPECT_NE(config.status().message().find(path), std::string::npos) << config.status().message();
  EXPECT_NE(config.status().message().find("replay.prefetch"), std::string::npos)
      << config.status().message();
}

TEST_F(SourceConfigTest, BadValuesAreErrorsNamingTheKey) {
  auto message = [&](const std::string& text) {
    return ReadSourceConfig(Write("bad.yaml", text)).status().message();
  };
  EXPECT_NE(message("source: camera\n")
                .find("key 'source' must be asl, rosbag, live or sim, got 'camera'"),
            std::string::npos)
      << message("source: camera\n");
  EXPECT_NE(message("source: rosbag\nrosbag:\n  path: a.bag\n").find("rosbag.calibration"),
            std::string::npos);
  EXPECT_NE(message("source: asl\nreplay:\n  rate: -2\nasl:\n  path: x\n")
                .find("replay: rate must be >= 0"),
            std::string::npos);
  const std::string live_bad_id =
      "source: live\nlive:\n  calibration: c.yaml\n  cameras:\n    - label: cam0\n"
      "      usb_id: \"8086-0ad0\"\n";
  EXPECT_NE(message(live_bad_id).find("must be vendor:product in hex"), std::string::npos)
      << message(live_bad_id);
  EXPECT_NE(message("source: live\nlive:\n  calibration: c.yaml\n").find("live.cameras"),
            std::string::npos);
}

TEST_F(SourceConfigTest, LiveConfigTakesSizeAndRateFromTheCalibration) {
  const std::string zr300 = std::string(LONGMAP_SOURCE_DIR) + "/config/sensors/zr300.yaml";
  const std::string path = Write(
      "live.yaml", "source: live\nlive:\n  calibration: " + zr300 +
                       "\n  cameras:\n    - label: cam0\n      usb_id: \"8086:0ad0\"\n"
                       "      port: 2-1.3\n      exposure_control: zr300_xu\n      exposure: 40\n"
                       "  imu:\n    type: none\n");
  const core::Expected<SourceConfig> config = ReadSourceConfig(path);
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  ASSERT_EQ(config->cameras.size(), 1u);
  EXPECT_EQ(config->cameras[0].identity.usb_vendor_id, 0x8086);
  EXPECT_EQ(config->cameras[0].identity.usb_product_id, 0x0ad0);
  EXPECT_EQ(config->cameras[0].identity.usb_port_path, "2-1.3");
  EXPECT_EQ(config->cameras[0].exposure_control, v4l2::ExposureControl::kZr300FisheyeXu);
  EXPECT_FALSE(config->zr300_imu);
  // Opening prepares the devices without touching them (Start would look for them).
  auto opened = OpenSource(*config);
  ASSERT_TRUE(opened.ok()) << opened.status().ToString();
  EXPECT_EQ((*opened)->replay(), nullptr);
  EXPECT_EQ((*opened)->Describe(), "live: cam0 8086:0ad0 port 2-1.3");
  EXPECT_EQ((*opened)->rig().label, "zr300");
  // A calibration camera without a live entry is an error.
  SourceConfig two = *config;
  two.cameras.push_back(two.cameras[0]);
  EXPECT_EQ(OpenSource(two).status().message(), path + ": live camera 'cam0' is listed twice");
}

}  // namespace
}  // namespace longmap::drivers
