#include "shared/loc/covisibility_filter.h"

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>

namespace longmap::loc {
namespace {

// A true cluster: 60 query keypoints matched to landmarks 0..59, each landmark seen by 3 of the
// keyframes 100..109 (the k neighbours of a keypoint are several observations of its landmark).
// Planted outliers: 200 matches to random landmarks in random keyframes 1000..20000, plus a
// tight decoy cluster of 8 matches on keyframes 5000..5001 sharing landmarks.
std::vector<IndexMatch> PlantedMatches(std::set<std::pair<uint32_t, uint32_t>>* truth) {
  std::vector<IndexMatch> matches;
  for (uint32_t q = 0; q < 60; ++q) {
    for (uint32_t o = 0; o < 3; ++o) matches.push_back({q, 0, q, 100 + (q + 3 * o) % 10, 40.0f + o});
    truth->insert({q, q});
  }
  std::mt19937_64 rng(4);
  std::uniform_int_distribution<uint32_t> keyframe(1000, 20000);
  std::uniform_int_distribution<uint32_t> landmark(1000, 400000);
  for (uint32_t i = 0; i < 200; ++i) matches.push_back({60 + i, 0, landmark(rng), keyframe(rng), 90.0f});
  for (uint32_t i = 0; i < 8; ++i) matches.push_back({300 + i, 0, 900000 + i / 2, 5000 + i % 2, 80.0f});
  std::shuffle(matches.begin(), matches.end(), rng);
  return matches;
}

TEST(CovisibilityFilterTest, KeepsTheTrueClusterAndRemovesPlantedOutliers) {
  std::set<std::pair<uint32_t, uint32_t>> truth;
  const std::vector<IndexMatch> matches = PlantedMatches(&truth);
  const CovisibilityResult result = FilterByCovisibility(matches, CovisibilityOptions{});
  ASSERT_TRUE(result.accepted);
  EXPECT_EQ(result.num_matches, 388);
  EXPECT_EQ(result.largest_component_matches, 180);
  std::set<std::pair<uint32_t, uint32_t>> kept;
  for (const Correspondence& c : result.correspondences) kept.insert({c.query, c.landmark});
  EXPECT_EQ(kept, truth);
  // Unique per (query, landmark), with the smallest distance of the three observations.
  EXPECT_EQ(result.correspondences.size(), 60u);
  for (const Correspondence& c : result.correspondences) EXPECT_EQ(c.distance, 40.0f);
  EXPECT_TRUE(std::is_sorted(result.correspondences.begin(), result.correspondences.end(),
                             [](const Correspondence& a, const Correspondence& b) { return a.query < b.query; }));
}

TEST(CovisibilityFilterTest, KeepsTheBestQuarterOfKeyframesButAtLeastFour) {
  // Keyframe k (0..19) has k + 1 matches to its own landmark: 20 keyframes, the best 5 kept.
  std::vector<IndexMatch> matches;
  for (uint32_t k = 0; k < 20; ++k) {
    for (uint32_t i = 0; i <= k; ++i) matches.push_back({i, 0, 100 + k, k, 1.0f});
  }
  CovisibilityOptions options;
  options.min_component_matches = 0;
  CovisibilityResult result = FilterByCovisibility(matches, options);
  EXPECT_EQ(result.num_keyframes, 20);
  EXPECT_EQ(result.num_kept_keyframes, 5);
  EXPECT_EQ(result.num_components, 5);  // unrelated keyframes: one component each
  EXPECT_EQ(result.largest_component_matches, 20);
  ASSERT_TRUE(result.accepted);
  for (const Correspondence& c : result.correspondences) EXPECT_EQ(c.landmark, 119u);

  // 6 keyframes: a quarter is 2, the minimum of 4 wins.
  matches.erase(std::remove_if(matches.begin(), matches.end(), [](const IndexMatch& m) { return m.keyframe >= 6; }),
                matches.end());
  result = FilterByCovisibility(matches, options);
  EXPECT_EQ(result.num_kept_keyframes, 4);
}

TEST(CovisibilityFilterTest, RejectsWhenTheLargestComponentIsTooSmall) {
  std::vector<IndexMatch> matches;
  // 10 matches in one component: not more than 10.
  for (uint32_t i = 0; i < 10; ++i) matches.push_back({i, 0, i, 7, 50.0f});
  const CovisibilityResult result = FilterByCovisibility(matches, CovisibilityOptions{});
  EXPECT_FALSE(result.accepted);
  EXPECT_EQ(result.largest_component_matches, 10);
  EXPECT_TRUE(result.correspondences.empty());
  matches.push_back({10, 0, 10, 7, 50.0f});
  EXPECT_TRUE(FilterByCovisibility(matches, CovisibilityOptions{}).accepted);
}

}  // namespace
}  // namespace longmap::loc
