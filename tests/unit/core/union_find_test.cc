#include "shared/core/union_find.h"

#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace longmap::core {
namespace {

TEST(UnionFindTest, StartsAsSingletons) {
  UnionFind sets(4);
  EXPECT_EQ(sets.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(sets.Find(i), i);
    EXPECT_EQ(sets.SetSize(i), 1u);
    EXPECT_EQ(sets.Smallest(i), i);
  }
  EXPECT_FALSE(sets.Same(0, 1));
}

TEST(UnionFindTest, UnionJoinsAndReportsWhetherItDid) {
  UnionFind sets(6);
  EXPECT_TRUE(sets.Union(4, 2));
  EXPECT_TRUE(sets.Union(5, 4));
  EXPECT_FALSE(sets.Union(2, 5));  // already one set
  EXPECT_TRUE(sets.Same(2, 5));
  EXPECT_FALSE(sets.Same(0, 2));
  EXPECT_EQ(sets.SetSize(5), 3u);
  EXPECT_EQ(sets.Smallest(5), 2u);
  EXPECT_EQ(sets.SetSize(0), 1u);
  EXPECT_EQ(sets.SetSize(1), 1u);
}

TEST(UnionFindTest, SmallerSetHangsUnderTheLarger) {
  UnionFind sets(5);
  sets.Union(1, 2);
  sets.Union(1, 3);
  const size_t big_root = sets.Find(1);
  sets.Union(4, 1);  // 4 alone joins the set of three: the root stays
  EXPECT_EQ(sets.Find(4), big_root);
  EXPECT_EQ(sets.Smallest(4), 1u);
}

// Against a brute-force labelling (flood fill of the same edges) on random graphs: the same
// partition, set sizes and smallest members, whatever the union order.
TEST(UnionFindTest, MatchesBruteForceComponents) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const size_t n = 1 + rng() % 200;
    const size_t num_edges = rng() % (2 * n);
    std::vector<std::pair<size_t, size_t>> edges;
    for (size_t e = 0; e < num_edges; ++e) edges.emplace_back(rng() % n, rng() % n);
    UnionFind sets(n);
    for (const auto& [a, b] : edges) sets.Union(a, b);

    std::vector<size_t> label(n);
    for (size_t i = 0; i < n; ++i) label[i] = i;
    for (bool changed = true; changed;) {
      changed = false;
      for (const auto& [a, b] : edges) {
        const size_t m = std::min(label[a], label[b]);
        if (label[a] != m || label[b] != m) {
          label[a] = label[b] = m;
          changed = true;
        }
      }
    }
    for (size_t i = 0; i < n; ++i) {
      EXPECT_EQ(sets.Smallest(i), label[i]) << "trial " << trial << " element " << i;
      const size_t expected_size = static_cast<size_t>(std::count(label.begin(), label.end(), label[i]));
      EXPECT_EQ(sets.SetSize(i), expected_size);
      for (size_t j = 0; j < n; j += 7) EXPECT_EQ(sets.Same(i, j), label[i] == label[j]);
    }
  }
}

}  // namespace
}  // namespace longmap::core
