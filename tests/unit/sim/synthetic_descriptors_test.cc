#include "shared/sim/synthetic_descriptors.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace longmap::sim {
namespace {

// Mean Hamming distance within tracks (consecutive and all pairs) and between landmarks.
struct DistanceStats {
  double within_consecutive = 0.0;
  double within_any = 0.0;
  double between = 0.0;
  double mean_bit_bias = 0.0;  // mean |p_bit - 0.5|
};

DistanceStats Measure(const AppearanceModel& model, int num_landmarks, int track_length) {
  FastNormalSampler rng(3);
  std::vector<float> c(model.num_coefficients());
  std::vector<std::vector<loc::Descriptor>> tracks;
  for (int l = 0; l < num_landmarks; ++l) {
    model.SampleLandmark(&rng, c.data());
    tracks.emplace_back(track_length);
    model.ObserveTrack(c.data(), track_length, 1.0, &rng, tracks.back().data());
  }
  DistanceStats s;
  int n_cons = 0, n_any = 0, n_between = 0;
  std::vector<int> ones(loc::kDescriptorBits, 0);
  for (int l = 0; l < num_landmarks; ++l) {
    for (int i = 0; i < track_length; ++i) {
      for (int b = 0; b < loc::kDescriptorBits; ++b) ones[b] += tracks[l][i].Bit(b);
      if (i > 0) {
        s.within_consecutive += loc::HammingDistance(tracks[l][i], tracks[l][i - 1]);
        ++n_cons;
      }
      for (int j = 0; j < i; ++j) {
        s.within_any += loc::HammingDistance(tracks[l][i], tracks[l][j]);
        ++n_any;
      }
    }
    if (l > 0) {
      s.between += loc::HammingDistance(tracks[l][0], tracks[l - 1][0]);
      ++n_between;
    }
  }
  s.within_consecutive /= n_cons;
  s.within_any /= n_any;
  s.between /= n_between;
  for (int b = 0; b < loc::kDescriptorBits; ++b) {
    s.mean_bit_bias += std::abs(static_cast<double>(ones[b]) / (num_landmarks * track_length) - 0.5);
  }
  s.mean_bit_bias /= loc::kDescriptorBits;
  return s;
}

TEST(SyntheticDescriptorsTest, DistancesMatchBriskStatistics) {
  const AppearanceModel model{AppearanceModelOptions{}};
  const DistanceStats s = Measure(model, 400, 12);
  // retrieval.md: observations of one landmark ~50 bits apart, unrelated descriptors ~256.
  EXPECT_GT(s.within_any, 35.0);
  EXPECT_LT(s.within_any, 75.0);
  EXPECT_LT(s.within_consecutive, s.within_any);  // drift: farther apart along the track
  EXPECT_GT(s.between, 225.0);
  EXPECT_LT(s.between, 270.0);
  // Biased bits, unlike fair coins (whose |p - 0.5| would be ~0.01 at this sample size).
  EXPECT_GT(s.mean_bit_bias, 0.03);
  std::printf("within consecutive %.1f any %.1f between %.1f bias %.3f\n", s.within_consecutive,
              s.within_any, s.between, s.mean_bit_bias);
}

TEST(SyntheticDescriptorsTest, FastNormalHasUnitMoments) {
  FastNormalSampler rng(1);
  double sum = 0.0, sum2 = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double v = rng.Next();
    sum += v;
    sum2 += v * v;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
}

}  // namespace
}  // namespace longmap::sim
