// `longmap record` and `longmap devices` end to end, through the built binary (LONGMAP_BIN_DIR):
// recording an ASL replay reproduces the dataset byte for byte; --duration-s cuts it; a paced
// replay records the same data with host stamps; bad input fails naming the file; `devices`
// lists what discovery and libusb see (nothing here) and identities from a fake sysfs tree.


#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "drivers/usb_imu/libusb_backend.h"
#include "drivers/v4l2/discovery.h"
#include "shared/core/atomic_file.h"
#include "shared/io/asl_dataset.h"
#include "tests/testing/cli_test.h"
#include "tests/unit/drivers/replay_test_data.h"

namespace longmap {
namespace {

namespace fs = std::filesystem;

class RecordReplayCliTest : public testing::CliTest {
 protected:
  std::string WriteConfig(const std::string& name, const std::string& text) {
    const std::string path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }

  // Every file under root, relative path -> contents.
  static std::map<std::string, std::string> Tree(const fs::path& root) {
    std::map<std::string, std::string> files;
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
      if (!entry.is_regular_file()) continue;
      files[fs::relative(entry.path(), root).string()] =
          core::ReadFileToString(entry.path().string()).value();
    }
    return files;
  }
};

TEST_F(RecordReplayCliTest, RecordingAnAslReplayReproducesTheDatasetByteForByte) {
  const drivers::replay::testing::TestSession session = drivers::replay::testing::MakeSession();
  ASSERT_TRUE(drivers::replay::testing::WriteAslSession(dir_ / "original", session).ok());
  const std::string config = WriteConfig(
      "replay.yaml",
      "source: asl\nreplay:\n  rate: 0\n  restamp_to_host: false\nasl:\n  path: original\n");
  const testing::RunResult r =
      Run("record --source '" + config + "' -o '" + (dir_ / "copy").string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = LastJsonLine(r.out);
  EXPECT_EQ(summary["command"], "record");
  EXPECT_EQ(summary["source"], "asl");
  EXPECT_EQ(summary["images"], nlohmann::json::array({10, 10}));
  EXPECT_EQ(summary["imu_samples"], 100);
  EXPECT_EQ(summary["source_drops"], 0);
  EXPECT_EQ(summary["recorder_drops"], 0);
  EXPECT_EQ(summary["interrupted"], false);
  ASSERT_EQ(summary["streams"].size(), 3u);
  EXPECT_EQ(summary["streams"][2]["name"], "imu0");
  EXPECT_EQ(summary["streams"][2]["frames"], 100);

  const auto original = Tree(dir_ / "original");
  const auto copy = Tree(dir_ / "copy");
  ASSERT_EQ(original.size(), copy.size());
  EXPECT_EQ(original.size(), 2u * 10u + 2u + 2u + 1u + 1u);  // PNGs, csvs, cam yamls, imu yaml+csv
  for (const auto& [path, bytes] : original) {
    ASSERT_TRUE(copy.count(path)) << path;
    EXPECT_TRUE(copy.at(path) == bytes) << path << " differs";
  }
}

TEST_F(RecordReplayCliTest, DurationCutsTheRecordingAfterTheFirstDatum) {
  const drivers::replay::testing::TestSession session = drivers::replay::testing::MakeSession();
  ASSERT_TRUE(drivers::replay::testing::WriteAslSession(dir_ / "original", session).ok());
  const std::string config = WriteConfig(
      "replay.yaml",
      "source: asl\nreplay:\n  rate: 0\n  restamp_to_host: false\nasl:\n  path: original\n");
  const testing::RunResult r = Run("record --source '" + config + "' -o '" +
                                   (dir_ / "cut").string() + "' --duration-s 0.2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = LastJsonLine(r.out);
  // IMU every 5 ms from t0 (41 up to t0 + 0.2 s), frames at t0 + 1 ms + k * 50 ms (k = 0..3).
  EXPECT_EQ(summary["imu_samples"], 41);
  EXPECT_EQ(summary["images"], nlohmann::json::array({4, 4}));
  EXPECT_NEAR(summary["span_s"].get<double>(), 0.2, 1e-12);
  const core::Expected<io::AslDataset> cut = io::AslDataset::Open((dir_ / "cut").string());
  ASSERT_TRUE(cut.ok()) << cut.status().ToString();
  EXPECT_EQ(cut->imu().back().t_ns, session.imu[40].t_ns);
}

TEST_F(RecordReplayCliTest, PacedReplayRecordsTheSameDataOnTheHostClock) {
  const drivers::replay::testing::TestSession session = drivers::replay::testing::MakeSession();
  ASSERT_TRUE(drivers::replay::testing::WriteAslSession(dir_ / "original", session).ok());
  const std::string config =
      WriteConfig("replay.yaml", "source: asl\nreplay:\n  rate: 20\nasl:\n  path: original\n");
  const testing::RunResult r =
      Run("record --source '" + config + "' -o '" + (dir_ / "paced").string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = LastJsonLine(r.out);
  EXPECT_EQ(summary["images"], nlohmann::json::array({10, 10}));
  EXPECT_EQ(summary["imu_samples"], 100);
  EXPECT_TRUE(summary.contains("replay_mean_lateness_ms"));
  const core::Expected<io::AslDataset> paced = io::AslDataset::Open((dir_ / "paced").string());
  ASSERT_TRUE(paced.ok()) << paced.status().ToString();
  // Host stamps 20x compressed: the recording's relative timing divided by 20, exactly.
  for (size_t i = 0; i < session.imu.size(); ++i) {
    EXPECT_EQ(paced->imu()[i].t_ns - paced->imu()[0].t_ns,
              (session.imu[i].t_ns - session.imu[0].t_ns) / 20);
    EXPECT_EQ(paced->imu()[i].accel_mps2, session.imu[i].accel_mps2);
  }
  EXPECT_EQ(paced->frames(1)[9].t_ns - paced->imu()[0].t_ns,
            (session.frames[1][9].t_ns - session.imu[0].t_ns) / 20);
}

TEST_F(RecordReplayCliTest, RecordingASimSourceAtRateZeroKeepsEveryFrame) {
  // 1 s of session 0 of `longmap sim city --sessions 1 --seed 3 --mono`, rendered live.
  const std::string config =
      WriteConfig("sim.yaml",
                  "source: sim\nreplay:\n  rate: 0\n  restamp_to_host: false\n"
                  "sim:\n  seed: 3\n  sessions: 1\n  session: 0\n  duration_s: 1\n  stereo: false\n"
                  "  threads: 2\n");
  const std::string out = (dir_ / "sim_recording").string();
  // The simulator ends by itself: record stops at the session's end, not at a wall-clock cut.
  const testing::RunResult r = Run("record --source '" + config + "' -o '" + out + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = LastJsonLine(r.out);
  EXPECT_EQ(summary["source"], "sim");
  EXPECT_EQ(summary["images"], nlohmann::json::array({21}));  // 0, 50, ..., 1000 ms
  EXPECT_EQ(summary["imu_samples"], 201);                     // 200 Hz, both ends included
  EXPECT_EQ(summary["source_drops"], 0);
  EXPECT_EQ(summary["recorder_drops"], 0);

  const core::Expected<io::AslDataset> recorded = io::AslDataset::Open(out);
  ASSERT_TRUE(recorded.ok()) << recorded.status().ToString();
  ASSERT_EQ(recorded->frames(0).size(), 21u);
  ASSERT_EQ(recorded->imu().size(), 201u);
  // The session's own clock: sim city's first session starts at 1.5e18 ns.
  const core::TimeNs t0_ns = 1'500'000'000'000'000'000;
  for (size_t k = 0; k < 21; ++k) {
    EXPECT_EQ(recorded->frames(0)[k].t_ns, t0_ns + static_cast<core::TimeNs>(k) * 50'000'000) << k;
  }
  EXPECT_EQ(recorded->imu().front().t_ns, t0_ns);
  EXPECT_EQ(recorded->imu().back().t_ns, t0_ns + core::kNsPerSecond);
  EXPECT_EQ(recorded->rig().cameras.size(), 1u);
  const core::Expected<cv::Mat> last = recorded->LoadImage(0, 20);
  ASSERT_TRUE(last.ok()) << last.status().ToString();
  EXPECT_EQ(last->cols, 752);
  EXPECT_EQ(last->rows, 480);
}

TEST_F(RecordReplayCliTest, BadInputFailsNamingTheFile) {
  const std::string missing = (dir_ / "missing.yaml").string();
  testing::RunResult r =
      Run("record --source '" + missing + "' -o '" + (dir_ / "x").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "x"));

  const std::string config = WriteConfig("nodata.yaml", "source: asl\nasl:\n  path: nothing\n");
  r = Run("record --source '" + config + "' -o '" + (dir_ / "x").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find((dir_ / "nothing").string()), std::string::npos) << r.err;

  const std::string bag_config =
      WriteConfig("bag.yaml", "source: rosbag\nrosbag:\n  path: missing.bag\n  calibration: " +
                                  std::string(LONGMAP_SOURCE_DIR) + "/config/sensors/sim.yaml\n");
  r = Run("record --source '" + bag_config + "' -o '" + (dir_ / "x").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find((dir_ / "missing.bag").string() + ": cannot read the ROS1 bag"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(Run("record --help").exit_code, 0);
}

TEST_F(RecordReplayCliTest, DevicesListsWhatDiscoveryAndLibusbSeeAndExitsZero) {
  const testing::RunResult r = Run("devices --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = LastJsonLine(r.out);
  ASSERT_TRUE(summary["cameras"].is_array());
  ASSERT_TRUE(summary["imus"].is_array());
  // The truth on this machine, from the same discovery code: no USB video node and no ZR300
  // here means two empty lists.
  if (drivers::v4l2::ListUsbVideoNodes("/sys", "/dev").empty()) {
    EXPECT_TRUE(summary["cameras"].empty()) << summary.dump();
  }
  auto usb = drivers::usb_imu::LibusbBackend::Create();
  if (!usb.ok() || (*usb)->ListDevices(0x8086, 0x0ad0).empty()) {
    EXPECT_TRUE(summary["imus"].empty()) << summary.dump();
  }
  std::printf("devices here: %s\n", summary.dump().c_str());
}

TEST_F(RecordReplayCliTest, DevicesReportsStableIdentitiesFromSysfs) {
  // A ZR300 fisheye node as sysfs shows it: video4linux/video3/device -> the USB interface
  // folder 2-1.3:1.3 under the USB device folder 2-1.3 (idVendor, idProduct, serial).
  const fs::path usb_dir = dir_ / "sys/devices/pci0000:00/usb2/2-1/2-1.3";
  fs::create_directories(usb_dir / "2-1.3:1.3");
  std::ofstream(usb_dir / "idVendor") << "8086\n";
  std::ofstream(usb_dir / "idProduct") << "0ad0\n";
  std::ofstream(usb_dir / "serial") << "ZR3001234\n";
  std::ofstream(usb_dir / "2-1.3:1.3/bInterfaceNumber") << "03\n";
  const fs::path node = dir_ / "sys/class/video4linux/video3";
  fs::create_directories(node);
  fs::create_symlink(usb_dir / "2-1.3:1.3", node / "device");
  fs::create_directories(dir_ / "dev");  // no device node: probing fails, the identity stays
  const testing::RunResult r = Run("devices --json --sysfs-root '" + (dir_ / "sys").string() +
                                   "' --dev-root '" + (dir_ / "dev").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = LastJsonLine(r.out);
  ASSERT_EQ(summary["cameras"].size(), 1u) << summary.dump();
  const nlohmann::json& camera = summary["cameras"][0];
  EXPECT_EQ(camera["node"], "video3");
  EXPECT_EQ(camera["device_path"], (dir_ / "dev/video3").string());
  EXPECT_EQ(camera["usb_id"], "8086:0ad0");
  EXPECT_EQ(camera["port_path"], "2-1.3");
  EXPECT_EQ(camera["serial"], "ZR3001234");
  EXPECT_EQ(camera["interface"], 3);
  EXPECT_TRUE(camera.contains("error"));
  EXPECT_NE(r.out.find("camera video3"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace longmap
