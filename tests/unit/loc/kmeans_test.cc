#include "shared/loc/kmeans.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace longmap::loc {
namespace {

TEST(KMeansTest, RecoversSeparatedClustersDeterministically) {
  constexpr int kDim = 5;
  constexpr int kClusters = 8;
  std::mt19937_64 rng(3);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  std::vector<std::array<float, kDim>> truth(kClusters);
  for (int c = 0; c < kClusters; ++c) {
    for (int r = 0; r < kDim; ++r) truth[c][r] = static_cast<float>(((c >> (r % 3)) & 1) * 2 + r * (c % 2));
  }
  std::vector<float> points;
  for (int i = 0; i < 4000; ++i) {
    for (int r = 0; r < kDim; ++r) points.push_back(truth[i % kClusters][r] + noise(rng));
  }
  KMeansOptions options;
  options.num_clusters = kClusters;
  KMeansSummary summary;
  auto codebook = TrainKMeans(points, kDim, options, &summary);
  ASSERT_TRUE(codebook.ok()) << codebook.status().ToString();
  // Each true centre has a word within 3 sigma-ish of it.
  for (int c = 0; c < kClusters; ++c) {
    float d2 = 0.0f;
    codebook->Nearest(truth[c].data(), &d2);
    EXPECT_LT(d2, 0.01f) << "cluster " << c;
  }
  EXPECT_NEAR(summary.mean_squared_error, kDim * 0.05 * 0.05, 0.003);

  auto again = TrainKMeans(points, kDim, options);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->centers_soa(), codebook->centers_soa());
}

TEST(KMeansTest, DistancesUseTheDimensionMajorLayout) {
  // Words (0, 0) and (3, 4) in 2-D, stored as [x0 x1 | y0 y1].
  const Codebook codebook(2, 2, {0.0f, 3.0f, 0.0f, 4.0f});
  const float x[2] = {3.0f, 0.0f};
  float d[2];
  codebook.SquaredDistances(x, d);
  EXPECT_FLOAT_EQ(d[0], 9.0f);
  EXPECT_FLOAT_EQ(d[1], 16.0f);
  EXPECT_EQ(codebook.Nearest(x), 0);
}

TEST(KMeansTest, RejectsTooFewPoints) {
  KMeansOptions options;
  options.num_clusters = 10;
  const std::vector<float> points(5 * 3, 0.0f);
  auto result = TrainKMeans(points, 3, options);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().message(), "kmeans: 5 points for 10 clusters");
}

}  // namespace
}  // namespace longmap::loc
