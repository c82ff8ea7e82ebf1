#include "shared/loc/kmeans.h"

#include <algorithm>
#include <bit>
#include <numeric>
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

// Random codebooks of awkward sizes (not multiples of the 4 or 8 SIMD lanes), some words
// duplicated so that exact ties occur, and the word order sorted by (distance, word) from the
// scalar kernel as truth.
TEST(KMeansTest, DispatchedKernelsEqualTheScalarReferenceExactly) {
  std::mt19937_64 rng(11);
  std::normal_distribution<float> gauss(0.0f, 3.0f);
#if defined(__x86_64__)
  ASSERT_TRUE(DistanceKernelSupported(DistanceKernel::kSse2));
#endif
  int compared = 0;
  for (int dim : {1, 5, 6}) {
    for (int k : {1, 3, 8, 13, 1000}) {
      std::vector<float> soa(static_cast<size_t>(dim) * k);
      for (float& v : soa) v = gauss(rng);
      if (k >= 8) {  // words 7 and 2 coincide with word 5: ties broken by the smaller index
        for (int r = 0; r < dim; ++r) {
          soa[static_cast<size_t>(r) * k + 7] = soa[static_cast<size_t>(r) * k + 5];
          soa[static_cast<size_t>(r) * k + 2] = soa[static_cast<size_t>(r) * k + 5];
        }
      }
      const Codebook codebook(dim, k, soa);
      for (int trial = 0; trial < 20; ++trial) {
        std::vector<float> x(static_cast<size_t>(dim));
        for (float& v : x) v = gauss(rng);
        if (trial == 0 && k >= 8) {  // exactly on the tied word
          for (int r = 0; r < dim; ++r) x[r] = soa[static_cast<size_t>(r) * k + 5];
        }
        std::vector<float> reference(static_cast<size_t>(k));
        codebook.SquaredDistances(x.data(), reference.data(), DistanceKernel::kScalar);
        for (int w = 0; w < k; ++w) {  // the scalar kernel against the formula
          float expected = 0.0f;
          for (int r = 0; r < dim; ++r) {
            const float diff = soa[static_cast<size_t>(r) * k + w] - x[r];
            expected += diff * diff;
          }
          ASSERT_NEAR(reference[w], expected, 1e-5f * (1.0f + expected));
        }
        std::vector<int> order(static_cast<size_t>(k));
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return reference[a] < reference[b]; });

        for (DistanceKernel kernel : {DistanceKernel::kScalar, DistanceKernel::kSse2, DistanceKernel::kAvx2,
                                      DistanceKernel::kAuto}) {
          if (!DistanceKernelSupported(kernel)) continue;
          std::vector<float> got(static_cast<size_t>(k));
          codebook.SquaredDistances(x.data(), got.data(), kernel);
          for (int w = 0; w < k; ++w) {
            ASSERT_EQ(std::bit_cast<uint32_t>(got[w]), std::bit_cast<uint32_t>(reference[w]))
                << "kernel " << static_cast<int>(kernel) << " dim " << dim << " word " << w;
          }
          for (int count : {1, 2, 8, k}) {
            if (count > k) continue;
            std::vector<int> words(static_cast<size_t>(count));
            std::vector<float> distances(static_cast<size_t>(count));
            codebook.NearestWords(x.data(), count, words.data(), distances.data(), kernel);
            for (int i = 0; i < count; ++i) {
              ASSERT_EQ(words[i], order[i]) << "kernel " << static_cast<int>(kernel) << " k " << k << " rank " << i;
              ASSERT_EQ(std::bit_cast<uint32_t>(distances[i]), std::bit_cast<uint32_t>(reference[order[i]]));
            }
            ++compared;
          }
        }
        float nearest_d = -1.0f;
        EXPECT_EQ(codebook.Nearest(x.data(), &nearest_d), order[0]);
        EXPECT_EQ(nearest_d, reference[order[0]]);
      }
    }
  }
  EXPECT_GT(compared, 0);
}

TEST(KMeansTest, NearestWordsBreaksTiesTowardTheSmallerWord) {
  // Four words in 1-D at 1, -1, 1, 3: from x = 0 words 0, 1, 2 tie at distance 1.
  const Codebook codebook(1, 4, {1.0f, -1.0f, 1.0f, 3.0f});
  const float x = 0.0f;
  int words[4];
  float d[4];
  for (DistanceKernel kernel : {DistanceKernel::kScalar, DistanceKernel::kSse2, DistanceKernel::kAvx2}) {
    if (!DistanceKernelSupported(kernel)) continue;
    codebook.NearestWords(&x, 4, words, d, kernel);
    EXPECT_EQ(words[0], 0);
    EXPECT_EQ(words[1], 1);
    EXPECT_EQ(words[2], 2);
    EXPECT_EQ(words[3], 3);
    EXPECT_EQ(d[0], 1.0f);
    EXPECT_EQ(d[3], 9.0f);
    codebook.NearestWords(&x, 2, words, d, kernel);
    EXPECT_EQ(words[0], 0);
    EXPECT_EQ(words[1], 1);
  }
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
