// `longmap optimize` and `longmap summarize` end to end: the built binary on a small perturbed
// synthetic VI map written by the test (known truth), then `longmap check` on each output.

#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mapper/synthetic/synthetic_vi_map.h"
#include "shared/map/storage.h"
#include "tests/testing/cli_test.h"

namespace longmap {
namespace {

using testing::RunResult;

class OptimizeCliTest : public testing::CliTest {
 protected:
  // Writes a perturbed two-mission map and returns its path; `truth` receives its truth.
  std::string WriteMap(const std::string& name, synthetic::SyntheticViMap* truth) {
    map::IdGenerator ids(41);
    synthetic::SyntheticViMapOptions options;
    options.num_missions = 2;
    options.keyframes = 80;
    options.landmarks = 1500;
    options.observations = 120 * options.keyframes;
    options.position_noise_m = 0.05;
    options.rotation_noise_rad = 0.01;
    options.landmark_noise_m = 0.05;
    options.seed = 41;
    *truth = synthetic::BuildSyntheticViMap(options, &ids).value();
    const std::string path = Path(name);
    EXPECT_TRUE(map::SaveMap(truth->map, path).ok());
    return path;
  }
};

double PositionRms(const map::Map& map, const synthetic::SyntheticViMap& truth) {
  double sum = 0.0;
  for (const auto& [id, state] : truth.true_states) {
    sum += (map.vertex(id).T_M_I.t() - state.T_M_I.t()).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(truth.true_states.size()));
}

TEST_F(OptimizeCliTest, OptimizeThenSummarizeGiveConsistentMapsCloserToTheTruth) {
  synthetic::SyntheticViMap truth;
  const std::string in = WriteMap("in.lmap", &truth);
  const std::string optimized = Path("optimized.lmap"), summary = Path("summary.lmap");

  RunResult r =
      Run("optimize '" + in + "' -o '" + optimized + "' --iterations 20 --threads 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = LastJsonLine(r.out);
  EXPECT_EQ(j["command"], "optimize");
  EXPECT_EQ(j["missions"], 2);
  EXPECT_EQ(j["vertices"], 80);
  EXPECT_EQ(j["imu_terms"], 78);
  EXPECT_GT(j["cross_mission_terms"].get<int>(), 0);
  EXPECT_LT(j["final_cost"].get<double>(), 0.1 * j["initial_cost"].get<double>());
  ASSERT_GE(j["history"].size(), 2u);  // per-iteration cost and time
  EXPECT_EQ(j["history"][0]["iteration"], 0);
  EXPECT_DOUBLE_EQ(j["history"][0]["cost"].get<double>(), j["initial_cost"].get<double>());
  EXPECT_NE(r.out.find("round iteration"), std::string::npos) << r.out;  // the printed table
  const map::Map after = map::LoadMap(optimized).value();
  const double before_rms = PositionRms(truth.map, truth), after_rms = PositionRms(after, truth);
  EXPECT_LT(after_rms, 0.5 * before_rms) << before_rms << " -> " << after_rms;
  r = Run("check '" + optimized + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(LastJsonLine(r.out)["consistent"], true);

  r = Run("summarize '" + optimized + "' -o '" + summary + "' --keep 400 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = LastJsonLine(r.out);
  EXPECT_EQ(s["command"], "summarize");
  EXPECT_EQ(s["kept"], 400);
  EXPECT_EQ(s["after"]["landmarks"], 400);
  EXPECT_EQ(s["keyframes"], 80);
  EXPECT_EQ(s["keyframes_short_after"], 0);  // 400 landmarks are enough for 30 per keyframe here
  EXPECT_GE(s["objective"].get<double>(), s["greedy_objective"].get<double>());
  r = Run("check '" + summary + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(LastJsonLine(r.out)["consistent"], true);
}

TEST_F(OptimizeCliTest, BadArgumentsAreCleanErrors) {
  synthetic::SyntheticViMap truth;
  const std::string in = WriteMap("in.lmap", &truth);
  RunResult r = Run("optimize '" + in + "' -o '" + Path("o.lmap") + "' --loss tukey");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("optimize option loss: expected cauchy, huber or none, got 'tukey'"),
            std::string::npos)
      << r.err;
  r = Run("summarize '" + in + "' -o '" + Path("s.lmap") + "' --keep 0");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("summarize option keep: expected >= 1, got 0"), std::string::npos) << r.err;
  r = Run("optimize '" + Path("missing.lmap") + "' -o '" + Path("o.lmap") + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("missing.lmap: cannot open map file"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace longmap
