// The map commands of `longmap` end to end: the built binary (LONGMAP_BIN_DIR) on small synthetic
// maps written in the test, whose contents are known by construction.

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "shared/core/atomic_file.h"
#include "shared/io/trajectory.h"
#include "shared/map/consistency.h"
#include "shared/map/storage.h"
#include "tests/testing/cli_test.h"
#include "tests/unit/map/synthetic_map.h"

namespace longmap {
namespace {

using testing::RunResult;

class MapCliTest : public testing::CliTest {
 protected:
  // Writes a synthetic map and returns its path.
  std::string WriteMap(const std::string& name, uint64_t id_seed, int missions = 1) {
    map::IdGenerator ids(id_seed);
    testing::SyntheticMapOptions options;
    options.num_missions = missions;
    options.vertices_per_mission = 40;
    options.vertex_spacing_m = 0.1;
    options.pixel_noise_px = 0.3;
    options.seed = id_seed;
    const std::string path = Path(name);
    EXPECT_TRUE(map::SaveMap(testing::BuildSyntheticMap(options, &ids).map, path).ok());
    return path;
  }

};

TEST_F(MapCliTest, StatsReportsTheMapsCounts) {
  const std::string path = WriteMap("a.lmap", 1);
  const map::Map map = map::LoadMap(path).value();
  const RunResult r = Run("stats '" + path + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = LastJsonLine(r.out);
  EXPECT_EQ(j["command"], "stats");
  EXPECT_EQ(j["missions"], 1);
  EXPECT_EQ(j["vertices"], map.num_vertices());
  EXPECT_EQ(j["landmarks"], map.num_landmarks());
  EXPECT_EQ(j["good_landmarks"], 0);  // nothing has evaluated quality yet
  EXPECT_EQ(j["observations"], map.num_observations());
  EXPECT_EQ(j["edges"]["imu"], map.num_vertices() - 1);
  EXPECT_EQ(j["edges"]["relative_pose"], map.num_vertices() - 1);
  EXPECT_EQ(j["edges"]["loop_closure"], 0);
}

TEST_F(MapCliTest, CheckPassesOnAGoodMapAndNamesTheProblemOfABrokenOne) {
  const std::string path = WriteMap("a.lmap", 2);
  RunResult r = Run("check '" + path + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(LastJsonLine(r.out)["consistent"], true);

  map::Map map = map::LoadMap(path).value();
  const map::VertexId v = map.MissionVertices(map.mission_ids()[0])[3];
  map.MutableVertex(v).gyro_bias.x() = std::nan("");
  const std::string broken = Path("broken.lmap");
  ASSERT_TRUE(map::SaveMap(map, broken).ok());
  r = Run("check '" + broken + "' --json");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(broken + ": vertex " + v.Hex() + ": pose, velocity or bias is not finite"),
            std::string::npos) << r.err;
  EXPECT_EQ(LastJsonLine(r.out)["consistent"], false);

  // A link to a landmark the file does not hold is refused when loading.
  map.MutableVertex(v).gyro_bias.x() = 0.0;
  map.MutableVertex(v).frames[0].landmark_ids[0] = map::LandmarkId(1, 2);
  ASSERT_TRUE(map::SaveMap(map, broken).ok());
  r = Run("check '" + broken + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("vertex " + v.Hex() + " camera 0: observes missing landmark "
                       "00000000000000010000000000000002"), std::string::npos) << r.err;

  // A damaged file is a clean error naming it.
  std::string bytes = core::ReadFileToString(path).value();
  bytes.resize(bytes.size() / 2);
  std::ofstream(Path("cut.lmap"), std::ios::binary) << bytes;
  r = Run("check '" + Path("cut.lmap") + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(Path("cut.lmap") + ": "), std::string::npos) << r.err;
  r = Run("stats '" + Path("missing.lmap") + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.lmap: cannot open map file"), std::string::npos) << r.err;
}

TEST_F(MapCliTest, KeyframeKeepsFewerVerticesAndAConsistentMap) {
  const std::string path = WriteMap("a.lmap", 3);
  // maplab's rules alone first (no landmark-support keyframes).
  RunResult r = Run("keyframe '" + path + "' -o '" + Path("kf.lmap") +
                    "' --kf-min-landmark-observations 0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = LastJsonLine(r.out);
  EXPECT_EQ(j["vertices_before"], 40);
  // 0.1 m a step: the distance rule fires every 8 vertices (0.8 m >= 0.75 m) before every-nth.
  EXPECT_EQ(j["vertices_after"], 6);  // 0, 8, 16, 24, 32, 39
  const map::Map out = map::LoadMap(Path("kf.lmap")).value();
  EXPECT_TRUE(map::CheckConsistency(out).ok());
  EXPECT_EQ(out.num_vertices(), 6u);
  EXPECT_EQ(j["after"]["edges"]["imu"], 5);

  r = Run("keyframe '" + path + "' -o '" + Path("kf2.lmap") + "' --kf-distance-m 100 --kf-every-nth 3 --kf-min-landmark-observations 0 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(LastJsonLine(r.out)["vertices_after"], 11);  // 0, 4, 8, ..., 36, 39
  // The default keeps extra vertices so that landmarks keep their support (4 observers each).
  r = Run("keyframe '" + path + "' -o '" + Path("kf4.lmap") + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json supported = LastJsonLine(r.out);
  EXPECT_GT(supported["vertices_after"].get<int>(), 6);
  EXPECT_EQ(supported["vertices_after"].get<int>(), 6 + supported["support_keyframes"].get<int>());
  EXPECT_TRUE(map::CheckConsistency(map::LoadMap(Path("kf4.lmap")).value()).ok());
  r = Run("keyframe '" + path + "' -o '" + Path("kf3.lmap") + "' --kf-every-nth 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("kf_every_nth: expected >= 1, got 0"), std::string::npos) << r.err;
}

TEST_F(MapCliTest, FilterLandmarksMarksAndRemoves) {
  const std::string path = WriteMap("a.lmap", 4);
  RunResult r = Run("filter-landmarks '" + path + "' -o '" + Path("q.lmap") + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json marked = LastJsonLine(r.out);
  const int good = marked["good"];
  const int bad = marked["bad"];
  EXPECT_GT(good, 0);
  EXPECT_EQ(good + bad, marked["after"]["landmarks"].get<int>());
  EXPECT_EQ(marked["after"]["good_landmarks"], good);

  // 1000 observers is more than any landmark has: all bad, and --remove deletes them all.
  r = Run("filter-landmarks '" + path + "' -o '" + Path("none.lmap") + "' --min-observers 1000 --remove --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json removed = LastJsonLine(r.out);
  EXPECT_EQ(removed["good"], 0);
  EXPECT_EQ(removed["after"]["landmarks"], 0);
  EXPECT_EQ(removed["after"]["observations"], 0);
  EXPECT_TRUE(map::CheckConsistency(map::LoadMap(Path("none.lmap")).value()).ok());
}

TEST_F(MapCliTest, RetriangulateUpdatesPositionsAndQuality) {
  const std::string path = WriteMap("a.lmap", 5);
  const RunResult r = Run("retriangulate '" + path + "' -o '" + Path("rt.lmap") + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = LastJsonLine(r.out);
  EXPECT_GT(j["triangulated"].get<int>(), 0);
  EXPECT_GT(j["good"].get<int>(), 0);
  EXPECT_LT(j["mean_reprojection_error_px"].get<double>(), 0.6);  // 0.3 px noise
  EXPECT_TRUE(map::CheckConsistency(map::LoadMap(Path("rt.lmap")).value()).ok());
}

TEST_F(MapCliTest, JoinPutsMissionsSideBySide) {
  const std::string a = WriteMap("a.lmap", 6);
  const std::string b = WriteMap("b.lmap", 7, /*missions=*/2);
  RunResult r = Run("join '" + a + "' '" + b + "' -o '" + Path("ab.lmap") + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(LastJsonLine(r.out)["missions"], 3);
  r = Run("check '" + Path("ab.lmap") + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // Joining a map with itself collides on every id.
  r = Run("join '" + a + "' '" + a + "' -o '" + Path("aa.lmap") + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("is in both maps"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(Path("aa.lmap")));
}

TEST_F(MapCliTest, ExportTrajWritesOneMissionsPoses) {
  const std::string path = WriteMap("two.lmap", 8, /*missions=*/2);
  RunResult r = Run("export-traj '" + path + "' -o '" + Path("t.txt") + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("the map has 2 missions; choose one with --mission"), std::string::npos) << r.err;

  r = Run("export-traj '" + path + "' -o '" + Path("t.txt") + "' --mission synthetic_1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(LastJsonLine(r.out)["poses"], 40);
  const io::Trajectory tum = io::ReadTrajectory(Path("t.txt"), io::TrajectoryFormat::kTum).value();
  ASSERT_EQ(tum.poses.size(), 40u);
  // Mission 1's vertices are the corridor poses placed by its T_G_M.
  const map::Map map = map::LoadMap(path).value();
  const map::MissionId m1 = map.mission_ids()[1];
  const map::VertexId v5 = map.MissionVertices(m1)[5];
  EXPECT_LT((tum.poses[5].T_W_B.t() - map.T_G_I(v5).t()).norm(), 1e-6);

  r = Run("export-traj '" + path + "' -o '" + Path("e.csv") + "' --mission " + m1.Hex() + " --format euroc");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::Trajectory euroc = io::ReadTrajectory(Path("e.csv"), io::TrajectoryFormat::kEuroc).value();
  ASSERT_EQ(euroc.poses.size(), 40u);
  EXPECT_EQ(euroc.poses[5].t_ns, map.vertex(v5).t_ns);
  r = Run("export-traj '" + path + "' -o '" + Path("x.txt") + "' --mission nope");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no mission 'nope'"), std::string::npos) << r.err;
}

TEST_F(MapCliTest, EveryCommandHasHelpAndRejectsBadArguments) {
  for (const char* command : {"stats", "check", "keyframe", "filter-landmarks", "retriangulate", "join", "export-traj"}) {
    RunResult r = Run(std::string(command) + " --help");
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_NE(r.out.find("longmap " + std::string(command)), std::string::npos) << command << r.out;
    r = Run(std::string(command) + " --no-such-flag");
    EXPECT_NE(r.exit_code, 0) << command;
  }
}

}  // namespace
}  // namespace longmap
