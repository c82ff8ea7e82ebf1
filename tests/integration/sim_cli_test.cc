// `longmap sim city|render` end to end: the built binary (LONGMAP_BIN_DIR) writes ASL datasets
// that io::AslDataset reads back, byte-identical for the same arguments.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "shared/core/atomic_file.h"
#include "shared/core/so3.h"
#include "shared/io/asl_dataset.h"
#include "tests/testing/cli_test.h"

namespace longmap {
namespace {

namespace fs = std::filesystem;

// Every command here is a `longmap sim` subcommand.
class SimCliTest : public testing::CliTest {
 protected:
  testing::RunResult Sim(const std::string& args) const { return Run("sim " + args); }
};

TEST_F(SimCliTest, CityWritesAslSessionsTheReaderOpensByteIdenticallyForTheSameArguments) {
  // Two short mono sessions, the second "months later".
  const std::string args = "--sessions 2 --duration-s 1 --mono --appearance-change 1 --seed 3";
  const testing::RunResult city =
      Sim("city --out '" + (dir_ / "a").string() + "' " + args + " --json");
  ASSERT_EQ(city.exit_code, 0) << city.err;
  const nlohmann::json j = LastJsonLine(city.out);
  ASSERT_EQ(j["sessions"].size(), 2u);
  EXPECT_GT(j["seconds"].get<double>(), 0.0);
  for (int s = 0; s < 2; ++s) {
    const nlohmann::json& session = j["sessions"][s];
    EXPECT_EQ(session["frames"], 21);        // 1 s at 20 Hz, both ends
    EXPECT_EQ(session["imu_samples"], 201);  // 1 s at 200 Hz
    EXPECT_GT(session["distance_m"].get<double>(), 0.0);
    EXPECT_DOUBLE_EQ(session["appearance_change"].get<double>(), s == 0 ? 0.0 : 1.0);
    const std::string path = session["path"];
    EXPECT_EQ(path, (dir_ / "a" / (s == 0 ? "session_00" : "session_01")).string());
    const core::Expected<io::AslDataset> dataset = io::AslDataset::Open(path);
    ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
    ASSERT_EQ(dataset->num_cameras(), 1u);
    EXPECT_EQ(dataset->frames(0).size(), 21u);
    EXPECT_EQ(dataset->imu().size(), 201u);
    ASSERT_TRUE(dataset->ground_truth().has_value());
    EXPECT_EQ(dataset->ground_truth()->poses.size(), 201u);
    EXPECT_TRUE(dataset->ground_truth()->poses[0].accel_bias.has_value());
    EXPECT_EQ(dataset->rig().cameras[0].camera.fx(), 458.654);
    const core::Expected<cv::Mat> image = dataset->LoadImage(0, 10);
    ASSERT_TRUE(image.ok()) << image.status().ToString();
    EXPECT_EQ(image->cols, 752);
    EXPECT_EQ(image->rows, 480);
    // Sessions are 30 days apart.
    EXPECT_EQ(dataset->imu().front().t_ns,
              1'500'000'000'000'000'000 + s * 30LL * 86400 * 1'000'000'000);
  }

  const testing::RunResult again = Sim("city --out '" + (dir_ / "b").string() + "' " + args);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  size_t files = 0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir_ / "a")) {
    if (!e.is_regular_file()) continue;
    const fs::path other = dir_ / "b" / fs::relative(e.path(), dir_ / "a");
    ASSERT_TRUE(fs::exists(other)) << other;
    ASSERT_EQ(core::ReadFileToString(e.path()).value(), core::ReadFileToString(other).value())
        << other;
    ++files;
  }
  EXPECT_GT(files, 2u * 21u);
}

TEST_F(SimCliTest, RenderAlongAGivenTrajectoryCopiesOrSynthesizesTheImu) {
  // A 1.5 s arc at walking speed as TUM, and a recorded-looking IMU csv over the same span.
  io::Trajectory gt;
  for (int k = 0; k <= 150; ++k) {
    const double t = 0.01 * k;
    io::StampedPose p;
    p.t_ns = 2'000'000'000LL + k * 10'000'000LL;
    p.T_W_B = core::SE3(core::ExpSO3(Eigen::Vector3d(0.0, 0.0, 0.3 * t)),
                        Eigen::Vector3d(1.2 * t, 0.1 * t * t, 1.5));
    gt.poses.push_back(p);
  }
  const std::string gt_path = (dir_ / "gt.txt").string();
  ASSERT_TRUE(io::WriteTrajectory(gt_path, gt, io::TrajectoryFormat::kTum).ok());
  std::string imu_csv =
      "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
      "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  for (int k = 0; k < 400; ++k) {
    imu_csv += std::to_string(1'500'000'000LL + k * 5'000'000LL) + ",0.01,0.02,0.3,0.1,0.2," +
               std::to_string(9.8 + 0.001 * k) + "\n";
  }
  const std::string imu_path = (dir_ / "imu.csv").string();
  ASSERT_TRUE(core::WriteFileAtomically(imu_path, imu_csv).ok());

  const testing::RunResult copied =
      Sim("render --groundtruth '" + gt_path + "' --imu '" + imu_path + "' --out '" +
          (dir_ / "r1").string() + "' --json");
  ASSERT_EQ(copied.exit_code, 0) << copied.err;
  const nlohmann::json j = LastJsonLine(copied.out);
  EXPECT_TRUE(j["imu_copied"].get<bool>());
  EXPECT_EQ(j["frames"], 31);
  const core::Expected<io::AslDataset> r1 = io::AslDataset::Open((dir_ / "r1").string());
  ASSERT_TRUE(r1.ok()) << r1.status().ToString();
  // The samples inside [2.0 s, 3.5 s] (the csv ends at 3.495 s), unchanged.
  ASSERT_EQ(r1->imu().size(), 300u);
  EXPECT_EQ(r1->imu().front().t_ns, 2'000'000'000);
  EXPECT_NEAR(r1->imu()[10].accel_mps2.z(), 9.8 + 0.001 * 110, 1e-9);
  EXPECT_EQ(r1->frames(0).front().t_ns, 2'000'000'000);
  EXPECT_EQ(r1->num_cameras(), 2u) << "the default sim rig is stereo";
  ASSERT_TRUE(r1->ground_truth().has_value());
  EXPECT_EQ(r1->ground_truth()->poses.size(), 151u);

  const testing::RunResult synthesized =
      Sim("render --groundtruth '" + gt_path + "' --calib '" + (dir_ / "r1").string() +
          "' --out '" + (dir_ / "r2").string() + "' --json");
  ASSERT_EQ(synthesized.exit_code, 0) << synthesized.err;
  EXPECT_FALSE(LastJsonLine(synthesized.out)["imu_copied"].get<bool>());
  const core::Expected<io::AslDataset> r2 = io::AslDataset::Open((dir_ / "r2").string());
  ASSERT_TRUE(r2.ok()) << r2.status().ToString();
  EXPECT_EQ(r2->imu().size(), 301u);
  // The synthesized accelerometer sees gravity plus the arc's centripetal acceleration.
  EXPECT_NEAR(r2->imu()[150].accel_mps2.norm(), 9.81, 0.3);
}

TEST_F(SimCliTest, BadArgumentsFailWithAClearMessage) {
  const testing::RunResult change =
      Sim("city --out '" + (dir_ / "c").string() + "' --appearance-change 2");
  EXPECT_EQ(change.exit_code, 1);
  EXPECT_NE(change.err.find("appearance change must be in [0, 1], got 2.000000"), std::string::npos)
      << change.err;
  const testing::RunResult route = Sim("city --out '" + (dir_ / "c").string() + "' --route bogus");
  EXPECT_EQ(route.exit_code, 1);
  EXPECT_NE(route.err.find("--route: route must be 'own' or 'shared', got 'bogus'"),
            std::string::npos)
      << route.err;
  const testing::RunResult missing = Sim("render --groundtruth '" + (dir_ / "none.csv").string() +
                                         "' --out '" + (dir_ / "c").string() + "'");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("none.csv"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace longmap
