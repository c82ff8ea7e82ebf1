// `longmap build` end to end: `longmap sim city --route shared` writes two short stereo sessions
// of one route, `longmap ingest` turns each into a single-session map, and `longmap build` joins,
// aligns, relaxes, merges and optimizes them into one map that `longmap check` accepts, with both
// missions aligned and a vertex ATE within the named tolerance. The step commands (align, relax,
// merge-landmarks) run on the joined map too. Bad pipeline files fail with a message naming them.

#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/cli_test.h"

namespace longmap {
namespace {

class BuildCliTest : public testing::CliTest {
 protected:
  // Two ingested sessions of one shared route; false (with a test failure) on error. ctest runs
  // every test in its own process, so the test that needs them does everything with one pair.
  bool MakeSessionMaps() {
    testing::RunResult r =
        Run("sim city --out '" + Path("sim") + "' --sessions 2 --duration-s 5 --stereo --route shared --seed 3");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    if (r.exit_code != 0) return false;
    for (const char* session : {"session_00", "session_01"}) {
      r = Run("ingest '" + Path("sim/") + session + "' -o '" + Path(std::string(session) + ".lmap") + "'");
      EXPECT_EQ(r.exit_code, 0) << r.err;
      if (r.exit_code != 0) return false;
    }
    return true;
  }
  std::string Maps() const { return "'" + Path("session_00.lmap") + "' '" + Path("session_01.lmap") + "'"; }
};

TEST_F(BuildCliTest, TwoSessionsOfOneRouteBecomeOneAlignedMapByBuildOrStepByStep) {
  ASSERT_TRUE(MakeSessionMaps());
  const std::string out = Path("built.lmap");
  testing::RunResult r = Run("build " + Maps() + " -o '" + out + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  nlohmann::json j = LastJsonLine(r.out);
  for (const char* key : {"missions", "aligned_missions", "vertices", "landmarks", "merged_landmarks",
                          "loop_edges", "seconds", "peak_rss_mb", "steps", "ate_rmse_m"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["missions"], 2);
  EXPECT_EQ(j["aligned_missions"], 2) << r.out << r.err;
  EXPECT_GT(j["merged_landmarks"].get<int>(), 0);
  EXPECT_GT(j["peak_rss_mb"].get<double>(), 0.0);
  ASSERT_TRUE(j["steps"].is_array());
  EXPECT_EQ(j["steps"][0]["name"], "join");
  EXPECT_EQ(j["steps"].size(), 10u);  // join + the 9 default steps
  // Two 5 s walks are mostly their starts; the 0.1 % target is for the 4 x 60 s run (report).
  const double max_ate_percent = 1.0;
  EXPECT_LT(j["ate_percent"].get<double>(), max_ate_percent) << r.out;

  r = Run("check '" + out + "'");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;

  // The step commands, one by one on the same sessions.
  const std::string joined = Path("joined.lmap");
  r = Run("join " + Maps() + " -o '" + joined + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string filtered = Path("filtered.lmap");
  r = Run("filter-landmarks '" + joined + "' -o '" + filtered + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;

  const std::string aligned = Path("aligned.lmap");
  r = Run("align '" + filtered + "' -o '" + aligned + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  j = LastJsonLine(r.out);
  EXPECT_EQ(j["aligned"].size(), 1u) << r.out;
  EXPECT_TRUE(j["unaligned"].empty());
  ASSERT_EQ(j["pairs"].size(), 1u);
  EXPECT_TRUE(j["pairs"][0]["accepted"].get<bool>());

  const std::string relaxed = Path("relaxed.lmap");
  r = Run("relax '" + aligned + "' -o '" + relaxed + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  j = LastJsonLine(r.out);
  EXPECT_GT(j["loop_edges_added"].get<int>(), 0) << r.out;
  EXPECT_TRUE(j["optimized"].get<bool>());

  const std::string merged = Path("merged.lmap");
  r = Run("merge-landmarks '" + relaxed + "' -o '" + merged + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  j = LastJsonLine(r.out);
  EXPECT_GT(j["merged_landmarks"].get<int>(), 0) << r.out;
  EXPECT_EQ(j["observations_before"], j["observations_after"]);
  r = Run("check '" + merged + "'");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}

TEST_F(BuildCliTest, BadPipelineFilesAreRejectedByName) {
  const std::string pipeline = Path("pipeline.yaml");
  std::ofstream(pipeline) << "steps: [align]\nrelax:\n  switch_varaince: 1.0\n";
  testing::RunResult r = Run("build '" + Path("none.lmap") + "' -o '" + Path("out.lmap") + "' --pipeline '" +
                             pipeline + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(pipeline), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("relax.switch_varaince"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace longmap
