// `longmap ingest` end to end: `longmap sim city` writes a short stereo session, ingest turns it
// into a map with --json and --traj, `longmap check` accepts the map, and the trajectory file
// holds one pose per vertex. Bad input fails with a message naming it.

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "shared/io/trajectory.h"
#include "tests/testing/cli_test.h"

namespace longmap {
namespace {

class IngestCliTest : public testing::CliTest {};

TEST_F(IngestCliTest, SimulatedSessionBecomesAConsistentMapWithinTheAccuracyTarget) {
  const std::string sim = Path("sim");
  testing::RunResult r =
      Run("sim city --out '" + sim + "' --sessions 1 --duration-s 5 --stereo --seed 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string dataset = sim + "/session_00";
  const std::string map = Path("session_00.lmap");
  const std::string traj = Path("session_00.tum");
  r = Run("ingest '" + dataset + "' -o '" + map + "' --traj '" + traj + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = LastJsonLine(r.out);
  for (const char* key : {"frames", "vertices", "landmarks", "observations", "distance_m",
                          "ms_per_frame_p50", "ms_per_frame_p99", "ate_rmse_m"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["frames"], 101);  // 5 s at 20 Hz, both ends
  // The walk stands for 1 s; static initialization needs 0.5 s of it.
  EXPECT_GE(j["vertices"].get<int>(), 80);
  EXPECT_EQ(j["segments"], 1);
  EXPECT_EQ(j["frames_lost"], 0);
  EXPECT_GT(j["landmarks"].get<int>(), 1000);
  EXPECT_GT(j["observations"].get<int>(), 5 * j["landmarks"].get<int>());
  EXPECT_EQ(j["imu_edges"].get<int>(), j["vertices"].get<int>() - 1);
  const double distance_m = j["ground_truth_distance_m"];
  EXPECT_GT(distance_m, 2.0);
  EXPECT_NEAR(j["distance_m"].get<double>(), distance_m, 0.05 * distance_m);
  const double max_ate_percent = 1.0;  // 5 s is mostly the start: looser than the 0.3 % target
  EXPECT_LT(j["ate_percent"].get<double>(), max_ate_percent) << r.out;
  EXPECT_GT(j["ms_per_frame_p50"].get<double>(), 0.0);
  EXPECT_GE(j["ms_per_frame_p99"].get<double>(), j["ms_per_frame_p50"].get<double>());

  r = Run("check '" + map + "' --json");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;

  const core::Expected<io::Trajectory> written = io::ReadTrajectory(traj, io::TrajectoryFormat::kTum);
  ASSERT_TRUE(written.ok()) << written.status().ToString();
  EXPECT_EQ(static_cast<int>(written->poses.size()), j["vertices"].get<int>());
}

TEST_F(IngestCliTest, MissingDatasetAndUnknownConfigKeyFailWithTheirName) {
  testing::RunResult r = Run("ingest '" + Path("nothing") + "' -o '" + Path("m.lmap") + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("nothing"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(Path("m.lmap")));

  const std::string config = Path("ingest.yaml");
  std::ofstream(config) << "vio:\n  estimator:\n    max_keyframez: 3\n";
  r = Run("ingest '" + Path("nothing") + "' -o '" + Path("m.lmap") + "' --config '" + config + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("ingest.yaml:3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("vio.estimator.max_keyframez"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace longmap
