// The localization commands end to end:
//   - sim (2 sessions, one route) -> ingest session_00 -> export-loc -> localize session_01:
//     frames localize, none is a false positive, positions are accurate;
//   - export-loc of a map built here keeps exactly the good landmarks, train-projection writes a
//     projection export-loc accepts, and a damaged localization map is refused by localize with
//     the file and the damage named;
//   - --config reads a yaml's `localizer:` section strictly (file:line:key);
//   - bench-loc on a small synthetic map: the JSON contract and its ground-truth scores.

#include <cstring>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "shared/core/atomic_file.h"
#include "shared/map/storage.h"
#include "tests/testing/cli_test.h"
#include "tests/unit/map/synthetic_map.h"

namespace longmap {
namespace {

class LocalizeCliTest : public testing::CliTest {};

TEST_F(LocalizeCliTest, ASecondSessionLocalizesInTheMapOfTheFirst) {
  const std::string sim = Path("sim");
  testing::RunResult r =
      Run("sim city --out '" + sim + "' --sessions 2 --duration-s 4 --stereo --route shared --seed 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string map = Path("s0.lmap");
  r = Run("ingest '" + sim + "/session_00' -o '" + map + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string loc = Path("s0.loc");
  r = Run("export-loc '" + map + "' -o '" + loc + "' --json");  // the projection in config/loc/
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json exported = LastJsonLine(r.out);
  EXPECT_GT(exported["landmarks"].get<int>(), 100);
  EXPECT_EQ(exported["keyframes_with_ground_truth"], exported["keyframes"]);

  r = Run("localize '" + loc + "' '" + sim + "/session_01' --stride 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = LastJsonLine(r.out);
  for (const char* key : {"frames", "localized", "recall", "false_positives", "median_position_error_m", "p50_ms",
                          "p99_ms"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_GE(j["frames"].get<int>(), 30);
  EXPECT_TRUE(j["scored"].get<bool>());
  EXPECT_GE(j["recall"].get<double>(), /*min_recall=*/0.8) << j.dump();
  EXPECT_EQ(j["false_positives"].get<int>(), 0) << j.dump();
  EXPECT_LT(j["median_position_error_m"].get<double>(), /*max_median_position_error_m=*/0.1) << j.dump();
}

TEST_F(LocalizeCliTest, ExportsTheGoodLandmarksAndRefusesADamagedMap) {
  map::IdGenerator ids(3);
  testing::SyntheticMapOptions options;
  options.vertices_per_mission = 40;
  testing::SyntheticMap synthetic = testing::BuildSyntheticMap(options, &ids);
  // Half the landmarks good: export-loc must keep exactly those (all have >= 4 observers here
  // or are counted as too few).
  int good = 0, good_with_observers = 0, good_tracks = 0;
  for (auto& [id, landmark] : synthetic.map.landmarks()) {
    const bool is_good = (id.lo() & 1) == 0;
    synthetic.map.MutableLandmark(id).quality = is_good ? map::LandmarkQuality::kGood : map::LandmarkQuality::kBad;
    good += is_good;
    good_with_observers += is_good && landmark.observations.size() >= 4;
    good_tracks += is_good && landmark.observations.size() >= 5;  // ProjectionTrainingOptions::min_track_length
  }
  ASSERT_GT(good_with_observers, 50);
  const std::string map_path = Path("corridor.lmap");
  ASSERT_TRUE(map::SaveMap(synthetic.map, map_path).ok());

  const std::string projection = Path("corridor.lmproj");
  testing::RunResult r = Run("train-projection '" + map_path + "' -o '" + projection + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json trained = LastJsonLine(r.out);
  EXPECT_EQ(trained["dimension"], 10);
  EXPECT_EQ(trained["tracks"].get<int>(), good_tracks);

  const std::string loc = Path("corridor.loc");
  r = Run("export-loc '" + map_path + "' -o '" + loc + "' --projection '" + projection + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = LastJsonLine(r.out);
  EXPECT_EQ(j["landmarks"].get<int>(), good_with_observers);
  EXPECT_EQ(j["rejected"]["bad_quality"].get<int>(), static_cast<int>(synthetic.map.num_landmarks()) - good);
  EXPECT_EQ(j["keyframes"].get<int>(), options.vertices_per_mission);

  // A flipped byte in the middle of the file (inside the index arrays).
  auto bytes = core::ReadFileToString(loc);
  ASSERT_TRUE(bytes.ok());
  std::string damaged = *bytes;
  damaged[damaged.size() / 2] ^= 0x20;
  ASSERT_TRUE(core::WriteFileAtomically(loc, damaged).ok());
  r = Run("localize '" + loc + "' '" + Path("no_dataset") + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(loc + ": chunk '"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("checksum mismatch (corrupt file)"), std::string::npos) << r.err;

  r = Run("export-loc '" + map_path + "' -o '" + loc + "' --projection '" + Path("none.lmproj") + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(Path("none.lmproj") + ": cannot open"), std::string::npos) << r.err;
}

TEST_F(LocalizeCliTest, ConfigIsTheLocalizerSectionReadStrictly) {
  // Read before the map: a bad tuning fails at once, naming file, line and key.
  std::ofstream(Path("bad.yaml")) << "fusion: {min_inliers: 20}\nlocalizer:\n  ransac:\n    min_inlier: 3\n";
  testing::RunResult r =
      Run("localize '" + Path("none.loc") + "' '" + Path("none") + "' --config '" + Path("bad.yaml") + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(Path("bad.yaml") + ":4: key 'localizer.ransac.min_inlier' is not a known option"),
            std::string::npos)
      << r.err;
  std::ofstream(Path("other.yaml")) << "fusion: {min_inliers: 20}\n";
  r = Run("localize '" + Path("none.loc") + "' '" + Path("none") + "' --config '" + Path("other.yaml") + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(Path("other.yaml") + ": no 'localizer' section"), std::string::npos) << r.err;
}

TEST_F(LocalizeCliTest, BenchLocReportsItsFiguresAgainstBruteForce) {
  const testing::RunResult r =
      Run("bench-loc --synthetic --keyframes 300 --landmarks 6000 --descriptors 100000 --queries 20 "
          "--baseline brute-force --baseline-queries 4 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = LastJsonLine(r.out);
  for (const char* key : {"p50_ms", "p99_ms", "recall", "false_positives", "index_bytes", "load_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["index_engine"]["frames"], 20);
  EXPECT_GE(j["recall"].get<double>(), /*min_recall=*/0.9);
  EXPECT_EQ(j["false_positives"], 0);
  EXPECT_LT(j["index_engine"]["median_position_error_m"].get<double>(), /*max_median_position_error_m=*/0.1);
  EXPECT_EQ(j["brute_force_baseline"]["frames"], 4);
  EXPECT_EQ(j["brute_force_baseline"]["false_positives"], 0);
  EXPECT_GE(j["recall_vs_brute_force"].get<double>(), 0.9);
  EXPECT_GT(j["index_bytes"].get<double>(), 100000 * 64.0);  // at least the raw descriptors

  const testing::RunResult bad = Run("bench-loc --synthetic --landmarks 1000 --descriptors 10");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("--descriptors must be >= 3 x --landmarks"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace longmap
