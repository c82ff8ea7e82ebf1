// Landmark summarization against known truth: the selection's objective equals the exact ILP
// optimum found by enumerating every subset on small problems, the hand-built case where greedy
// alone is suboptimal is solved exactly, partitioned solves never lose to greedy, and on a map the
// kept count is N, every keyframe keeps its coverage where feasible and the map stays consistent.

#include <algorithm>
#include <numeric>
#include <random>
#include <unordered_set>
#include <vector>

#include <gtest/gtest.h>

#include "mapper/synthetic/synthetic_vi_map.h"
#include "mapper/summarization/coverage_selection.h"
#include "mapper/summarization/landmark_summarization.h"
#include "shared/map/consistency.h"

namespace longmap::summarization {
namespace {

// The ILP's optimum by brute force: J over every subset of exactly `keep` landmarks.
double BruteForceOptimum(const CoverageProblem& p, int keep, double lambda) {
  const int n = static_cast<int>(p.scores.size());
  std::vector<char> x(n, 0);
  std::fill(x.end() - keep, x.end(), 1);
  double best = -1e300;
  do {
    best = std::max(best, CoverageObjective(p, x, lambda));
  } while (std::next_permutation(x.begin(), x.end()));
  return best;
}

CoverageProblem RandomProblem(std::mt19937* rng, int landmarks, int keyframes, int per_keyframe,
                              int required) {
  CoverageProblem p;
  std::uniform_int_distribution<int> score(1, 20), pick(0, landmarks - 1);
  for (int l = 0; l < landmarks; ++l) p.scores.push_back(score(*rng));
  for (int k = 0; k < keyframes; ++k) {
    std::vector<int> seen;
    while (static_cast<int>(seen.size()) < per_keyframe) {
      const int l = pick(*rng);
      if (std::find(seen.begin(), seen.end(), l) == seen.end()) seen.push_back(l);
    }
    p.keyframe_landmarks.push_back(seen);
    p.required.push_back(required);
  }
  return p;
}

TEST(SelectLandmarks, MatchesTheExactIlpOptimumOnSmallProblems) {
  std::mt19937 rng(21);
  int greedy_suboptimal = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const CoverageProblem p = RandomProblem(&rng, 14, 8, 5, 3);
    const int keep = 3 + trial % 5;
    for (const double lambda : {21.0, 3.0}) {  // coverage first, and a trade-off
      const CoverageSelection s = SelectLandmarks(p, keep, lambda, {}).value();
      EXPECT_EQ(std::count(s.selected.begin(), s.selected.end(), 1), keep);
      EXPECT_NEAR(s.objective, BruteForceOptimum(p, keep, lambda), 1e-9) << "trial " << trial;
      EXPECT_NEAR(s.objective, CoverageObjective(p, s.selected, lambda), 1e-9);
      EXPECT_LE(s.greedy_objective, s.objective + 1e-9);
      EXPECT_EQ(s.partitions, 1);
      EXPECT_EQ(s.partitions_proven_optimal, 1);
      greedy_suboptimal += s.greedy_objective < s.objective - 1e-9 ? 1 : 0;
    }
  }
  // The exact step matters: on some of these instances greedy alone falls short.
  EXPECT_GT(greedy_suboptimal, 0);
}

TEST(SelectLandmarks, SolvesTheCaseWhereGreedyFailsExactly) {
  // Two keyframes needing one landmark each. A sees both but scores 0; B and C see one each and
  // score 10. Greedy takes A first (gain 0 + 2 * 11 = 22 > 10 + 11), then B: J = 10. The optimum
  // {B, C} covers both too: J = 20.
  CoverageProblem p;
  p.scores = {0.0, 10.0, 10.0};
  p.keyframe_landmarks = {{0, 1}, {0, 2}};
  p.required = {1, 1};
  const CoverageSelection s = SelectLandmarks(p, 2, 11.0, {}).value();
  EXPECT_DOUBLE_EQ(s.greedy_objective, 10.0);
  EXPECT_DOUBLE_EQ(s.objective, 20.0);
  EXPECT_EQ(s.selected, (std::vector<char>{0, 1, 1}));
  CoverageSelectionOptions greedy_only;
  greedy_only.exact = false;
  EXPECT_EQ(SelectLandmarks(p, 2, 11.0, greedy_only).value().selected,
            (std::vector<char>{1, 1, 0}));
}

TEST(SelectLandmarks, PartitionedSolvesKeepTheBudgetAndNeverLoseToGreedy) {
  std::mt19937 rng(22);
  const CoverageProblem p = RandomProblem(&rng, 400, 120, 25, 8);
  CoverageSelectionOptions options;
  options.partition_size = 50;
  const CoverageSelection s = SelectLandmarks(p, 100, 21.0, options).value();
  EXPECT_EQ(s.partitions, 8);
  EXPECT_EQ(std::count(s.selected.begin(), s.selected.end(), 1), 100);
  EXPECT_GE(s.objective, s.greedy_objective - 1e-9);
  // More landmarks asked for than exist: all of them.
  const CoverageSelection all = SelectLandmarks(p, 1000, 21.0, options).value();
  EXPECT_EQ(std::count(all.selected.begin(), all.selected.end(), 1), 400);
}

TEST(SelectLandmarks, RefusesMalformedProblems) {
  CoverageProblem p;
  p.scores = {1.0, 2.0};
  p.keyframe_landmarks = {{0, 0}};
  p.required = {1};
  EXPECT_EQ(SelectLandmarks(p, 1, 3.0, {}).status().message(),
            "coverage problem: keyframe 0: landmark index 0 out of range or repeated");
  p.keyframe_landmarks = {{0, 2}};
  EXPECT_EQ(SelectLandmarks(p, 1, 3.0, {}).status().message(),
            "coverage problem: keyframe 0: landmark index 2 out of range or repeated");
  p.keyframe_landmarks = {{0, 1}};
  EXPECT_EQ(SelectLandmarks(p, 1, 0.0, {}).status().message(),
            "summarize: slack weight must be > 0, got 0.000000");
}

synthetic::SyntheticViMap SmallMap(uint64_t seed) {
  map::IdGenerator ids(seed);
  synthetic::SyntheticViMapOptions o;
  o.keyframes = 100;
  o.landmarks = 4000;
  o.observations = 150 * o.keyframes;
  o.seed = seed;
  return synthetic::BuildSyntheticViMap(o, &ids).value();
}

TEST(SummarizeLandmarks, KeepsNLandmarksCoveringEveryKeyframeAndAConsistentMap) {
  synthetic::SyntheticViMap s = SmallMap(31);
  map::Map& map = s.map;
  int64_t candidates = 0;
  for (const auto& [id, l] : map.landmarks()) candidates += l.quality != map::LandmarkQuality::kBad;
  ASSERT_GT(candidates, 1000);
  SummarizationOptions options;
  options.keep = 600;
  options.selection.partition_size = 300;  // several partitions, as on a large map
  const SummarizationReport report = SummarizeLandmarks(&map, options).value();
  EXPECT_TRUE(map::CheckConsistency(map).ok());
  EXPECT_EQ(report.kept, 600);
  EXPECT_EQ(static_cast<int64_t>(map.num_landmarks()), 600);
  EXPECT_EQ(report.candidates, candidates);
  EXPECT_EQ(report.removed, report.landmarks_before - 600);
  EXPECT_GE(report.objective, report.greedy_objective);
  EXPECT_GT(report.partitions, 1);
  // Coverage: every keyframe keeps at least min(30, what it saw) landmarks; here all saw >= 30.
  EXPECT_EQ(report.keyframes_short_possible, 0);
  EXPECT_EQ(report.keyframes_short_after, 0);
  for (const auto& [id, v] : map.vertices()) {
    EXPECT_GE(map.LandmarksSeenBy(id).size(), 30u) << id.Hex();
  }
  int64_t observations = 0;
  for (const auto& [id, l] : map.landmarks()) {
    EXPECT_NE(l.quality, map::LandmarkQuality::kBad);
    observations += static_cast<int64_t>(l.observations.size());
  }
  EXPECT_EQ(observations, report.observations_after);
  EXPECT_EQ(static_cast<int64_t>(map.num_observations()), report.observations_after);
}

// Without a coverage requirement the score alone decides: observation count keeps the N most
// observed candidates, fewest_descriptors the N least observed (so the fewest descriptors).
TEST(SummarizeLandmarks, TheScoreDecidesOnceCoverageIsMet) {
  for (const SummarizationScore score : {SummarizationScore::kObservations, SummarizationScore::kFewestDescriptors}) {
    synthetic::SyntheticViMap s = SmallMap(33);
    std::vector<int64_t> counts;
    for (const auto& [id, l] : s.map.landmarks()) {
      if (l.quality != map::LandmarkQuality::kBad && !l.observations.empty()) {
        counts.push_back(static_cast<int64_t>(l.observations.size()));
      }
    }
    ASSERT_GT(counts.size(), 600u);
    std::sort(counts.begin(), counts.end());
    if (score == SummarizationScore::kObservations) std::reverse(counts.begin(), counts.end());
    const int64_t expected = std::accumulate(counts.begin(), counts.begin() + 600, int64_t{0});
    SummarizationOptions options;
    options.keep = 600;
    options.min_per_keyframe = 0;
    options.score = score;
    const SummarizationReport report = SummarizeLandmarks(&s.map, options).value();
    EXPECT_EQ(report.observations_after, expected) << SummarizationScoreName(score);
    EXPECT_TRUE(map::CheckConsistency(s.map).ok());
  }
  EXPECT_EQ(SummarizationScoreFromName("fewest_descriptors").value(), SummarizationScore::kFewestDescriptors);
  EXPECT_EQ(SummarizationScoreFromName("observations").value(), SummarizationScore::kObservations);
  EXPECT_EQ(SummarizationScoreFromName("most").status().message(),
            "summarize score: expected observations or fewest_descriptors, got 'most'");
}

TEST(SummarizeLandmarks, ReportsKeyframesThatCannotBeCoveredAndRefusesBadOptions) {
  synthetic::SyntheticViMap s = SmallMap(32);
  SummarizationOptions options;
  options.keep = 100;  // 100 landmarks for 100 keyframes cannot give each 30
  const SummarizationReport report = SummarizeLandmarks(&s.map, options).value();
  EXPECT_EQ(report.kept, 100);
  EXPECT_GT(report.keyframes_short_after, 0);
  EXPECT_TRUE(map::CheckConsistency(s.map).ok());
  options.keep = 0;
  EXPECT_EQ(SummarizeLandmarks(&s.map, options).status().message(),
            "summarize option keep: expected >= 1, got 0");
}

}  // namespace
}  // namespace longmap::summarization
