#pragma once

// Realistic synthetic BRISK descriptors, for `longmap bench-loc --synthetic`, the benchmark and
// the tests. Independent fair coin bits (the usual synthetic model) favour hashing and make any
// learned projection pointless; real BRISK bits are intensity comparisons between nearby points of
// a smoothed patch, so they are biased (a keypoint is a blob or corner: brighter or darker centre)
// and strongly correlated (pairs share sample points and the patch's low frequencies). This model
// generates them the same way:
//   patch intensity  I(x) = bias * profile(|x|) + sum_k c_k a_k cos(w_k . x + theta_k)
//   with a 1/f amplitude spectrum a_k (natural images), sampled at BRISK's 60-point pattern
//   (rings of 1, 10, 14, 15, 20 points), bit j = [I(x_a(j)) > I(x_b(j)) + pixel noise] over the
//   512 shortest pairs.
// A landmark is a coefficient vector c ~ N(0, I); an observation adds a per-track appearance
// drift (an AR(1) walk along the track: viewpoint and lighting change smoothly) and independent
// noise. The default noise puts two observations of one landmark ~54 bits apart (37 for consecutive ones,
// 71 for the ends of a 16-long track) and unrelated descriptors ~240 apart, the closest of a few
// thousand unrelated pairs ~80, as measured for BRISK (retrieval.md).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "shared/loc/binary_descriptor.h"

namespace longmap::sim {

// Fast approximate standard normals: 16 random bits index a table of the inverse normal CDF at
// bin centres (tails cut at ~4.3 sigma), so one 64-bit draw gives four samples. std::normal_
// distribution is ~20x slower, which matters for the ~10^9 samples of a paper-scale map.
class FastNormalSampler {
 public:
  explicit FastNormalSampler(uint64_t seed);
  float Next();
  // Uniform 64 random bits (xoshiro256**).
  uint64_t NextBits();
  // Uniform in [0, 1).
  double NextUniform() { return static_cast<double>(NextBits() >> 11) * 0x1.0p-53; }

 private:
  std::array<uint64_t, 4> state_;
  uint64_t buffer_ = 0;
  int remaining_ = 0;
  const std::vector<float>* table_;
};

struct AppearanceModelOptions {
  int num_basis = 48;              // smooth patch functions (coefficients per landmark)
  double min_wavelength_px = 4.0;  // finest patch structure
  double max_wavelength_px = 48.0; // coarsest patch structure
  double spectrum_exponent = 1.0;  // amplitude ~ 1 / frequency^exponent
  double profile_bias = 0.7;       // amplitude of the blob/corner profile (biases radial bits)
  double drift_sigma = 0.35;       // stationary std of the per-track drift, per coefficient
  double drift_correlation = 0.9;  // AR(1) coefficient between consecutive observations
  double noise_sigma = 0.1;        // independent noise per observation, per coefficient
  double pixel_noise = 0.04;       // noise on each sampled intensity
  uint64_t seed = 7;               // the pattern and the basis
};

class AppearanceModel {
 public:
  explicit AppearanceModel(const AppearanceModelOptions& options);
  const AppearanceModelOptions& options() const { return options_; }
  int num_coefficients() const { return options_.num_basis; }

  // A landmark's appearance: num_coefficients() standard normals.
  void SampleLandmark(FastNormalSampler* rng, float* coefficients) const;

  // `count` consecutive observations of one landmark (one track), each with the drift walk and
  // fresh noise; noise_scale multiplies every noise term (1 = the map's own sessions; more for an
  // appearance change).
  void ObserveTrack(const float* coefficients, int count, double noise_scale,
                    FastNormalSampler* rng, loc::Descriptor* out) const;

 private:
  // Descriptors from the patch coefficients of n observations (columns of `coefficients`).
  void Render(const Eigen::MatrixXf& coefficients, FastNormalSampler* rng, double noise_scale,
              loc::Descriptor* out) const;

  AppearanceModelOptions options_;
  Eigen::MatrixXf basis_;                      // 60 x num_basis: intensity per point and basis
  Eigen::VectorXf profile_;                    // 60: the blob profile per point
  std::vector<std::array<uint8_t, 2>> pairs_;  // 512 (a, b) sample-point pairs
};

}  // namespace longmap::sim
