#include "shared/core/random.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include <gtest/gtest.h>

namespace longmap::core {
namespace {

// The algorithms moved onto Random keep their seeded results only if its draws are the very
// values of the standard distributions over a std::mt19937_64 with the same seed.
TEST(RandomTest, DrawsEqualTheStandardDistributionsOverTheSameEngine) {
  for (const uint64_t seed : {uint64_t{0}, uint64_t{1}, uint64_t{42}}) {
    Random random(seed);
    std::mt19937_64 engine(seed);
    std::uniform_int_distribution<size_t> pick(0, 996);
    std::uniform_int_distribution<int> pick_int(-5, 17);
    for (int i = 0; i < 200; ++i) {
      ASSERT_EQ(random.UniformInt<size_t>(0, 996), pick(engine)) << "seed " << seed << " draw " << i;
      ASSERT_EQ(random.UniformInt(-5, 17), pick_int(engine));
      ASSERT_EQ(random.UniformReal(0.0, 3.5), std::uniform_real_distribution<double>(0.0, 3.5)(engine));
    }
    std::normal_distribution<double> normal(2.0, 0.5);
    for (int i = 0; i < 101; ++i) ASSERT_EQ(random.Gaussian(2.0, 0.5), normal(engine));
    std::vector<int> a(50), b(50);
    std::iota(a.begin(), a.end(), 0);
    std::iota(b.begin(), b.end(), 0);
    random.Shuffle(a.begin(), a.end());
    std::shuffle(b.begin(), b.end(), engine);
    EXPECT_EQ(a, b);
  }
}

TEST(RandomTest, EverySeedIsOneFixedStream) {
  Random a(0), b(0), c(1);
  std::vector<uint64_t> x, y, z;
  for (int i = 0; i < 20; ++i) {
    x.push_back(a.UniformInt<uint64_t>(0, ~uint64_t{0}));
    y.push_back(b.UniformInt<uint64_t>(0, ~uint64_t{0}));
    z.push_back(c.UniformInt<uint64_t>(0, ~uint64_t{0}));
  }
  EXPECT_EQ(x, y);
  EXPECT_NE(x, z);
  // std::mt19937_64's 10000th output for the default seed 5489 is fixed by the standard.
  Random standard(5489);
  for (int i = 0; i < 9999; ++i) standard.engine()();
  EXPECT_EQ(standard.engine()(), 9981545732273789042ull);
}

TEST(RandomTest, FromEntropyCanBeReplayedFromItsSeed) {
  Random fresh = Random::FromEntropy();
  Random replay(fresh.seed());
  for (int i = 0; i < 20; ++i) EXPECT_EQ(fresh.UniformInt(0, 1000000), replay.UniformInt(0, 1000000));
  Random other = Random::FromEntropy();
  EXPECT_NE(other.seed(), fresh.seed());  // 64 bits of entropy: a collision is a broken device
}

TEST(RandomTest, GaussianHasItsMeanAndDeviation) {
  Random random(7);
  constexpr int kN = 200000;
  double sum = 0.0, sum_sq = 0.0;
  for (int i = 0; i < kN; ++i) {
    const double g = random.Gaussian(3.0, 2.0);
    sum += g;
    sum_sq += g * g;
  }
  const double mean = sum / kN;
  const double stddev = std::sqrt(sum_sq / kN - mean * mean);
  // Standard error of the mean 2 / sqrt(2e5) = 0.0045; of the deviation ~0.0032.
  EXPECT_NEAR(mean, 3.0, 0.02);
  EXPECT_NEAR(stddev, 2.0, 0.02);
}

TEST(RandomTest, UniformDrawsStayInTheirRange) {
  Random random(3);
  std::vector<int> counts(6, 0);
  for (int i = 0; i < 60000; ++i) ++counts[static_cast<size_t>(random.UniformInt(0, 5))];
  for (const int c : counts) EXPECT_NEAR(c, 10000, 400);  // ~4 standard deviations
  for (int i = 0; i < 1000; ++i) {
    const double u = random.UniformReal(-1.0, 2.0);
    EXPECT_GE(u, -1.0);
    EXPECT_LT(u, 2.0);
  }
  int heads = 0;
  for (int i = 0; i < 10000; ++i) heads += random.Bernoulli(0.25);
  EXPECT_NEAR(heads, 2500, 200);
}

TEST(RandomTest, SampleDrawsDistinctIndicesUniformly) {
  Random random(11);
  std::vector<int> hits(10, 0);
  for (int trial = 0; trial < 5000; ++trial) {
    const std::vector<size_t> s = random.Sample(10, 3);
    ASSERT_EQ(s.size(), 3u);
    EXPECT_EQ(std::set<size_t>(s.begin(), s.end()).size(), 3u);
    for (const size_t i : s) {
      ASSERT_LT(i, 10u);
      ++hits[i];
    }
  }
  for (const int h : hits) EXPECT_NEAR(h, 1500, 150);  // each index in 3/10 of the samples
  EXPECT_EQ(random.Sample(4, 4).size(), 4u);
  EXPECT_TRUE(random.Sample(4, 0).empty());
}

}  // namespace
}  // namespace longmap::core
