#pragma once

// Seeded randomness for the algorithms (RANSAC sampling, k-means++ seeding, test scenes): one
// engine, std::mt19937_64, owned by a Random that the caller creates and passes. There is no
// global generator, so two runs with the same seeds draw the same numbers whatever else ran.
//
// Seeds: every seed, 0 included, names one fixed stream. An unrepeatable stream is asked for by
// name with FromEntropy(), never by a magic seed value; its seed() can be logged and passed back
// to Random(seed) to replay the run.
//
// The draws are the standard distributions over the engine, built per call. The engine's output
// is fixed by the standard; the distributions are the standard library's (libstdc++ here), whose
// uniform_int_distribution and uniform_real_distribution keep no state between calls: a Random
// gives exactly the values that those distributions applied to a std::mt19937_64 with the same
// seed give, so code that used them directly keeps its seeded results bit for bit. Gaussian()
// keeps one std::normal_distribution, which draws its values in pairs.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <random>
#include <type_traits>
#include <utility>
#include <vector>

#include "shared/core/check.h"

namespace longmap::core {

class Random {
 public:
  explicit Random(uint64_t seed) : seed_(seed), engine_(seed) {}
  // Seeded from std::random_device.
  static Random FromEntropy() {
    std::random_device device;
    return Random((static_cast<uint64_t>(device()) << 32) ^ device());
  }

  uint64_t seed() const { return seed_; }

  // Uniform in [lo, hi], both included.
  template <typename Int>
  Int UniformInt(Int lo, Int hi) {
    static_assert(std::is_integral_v<Int>);
    LONGMAP_CHECK(lo <= hi, "Random::UniformInt: empty range");
    return std::uniform_int_distribution<Int>(lo, hi)(engine_);
  }
  // Uniform in [lo, hi).
  double UniformReal(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(engine_);
  }
  double Gaussian(double mean = 0.0, double stddev = 1.0) {
    return normal_(engine_, std::normal_distribution<double>::param_type(mean, stddev));
  }
  bool Bernoulli(double p) { return std::bernoulli_distribution(p)(engine_); }

  template <typename RandomIt>
  void Shuffle(RandomIt first, RandomIt last) {
    std::shuffle(first, last, engine_);
  }
  // k distinct indices from [0, n), in random order (a partial Fisher-Yates shuffle).
  std::vector<size_t> Sample(size_t n, size_t k) {
    LONGMAP_CHECK(k <= n, "Random::Sample: more indices asked than there are");
    std::vector<size_t> all(n);
    for (size_t i = 0; i < n; ++i) all[i] = i;
    for (size_t i = 0; i < k; ++i) std::swap(all[i], all[UniformInt<size_t>(i, n - 1)]);
    all.resize(k);
    return all;
  }

  // For the standard algorithms that take a generator.
  std::mt19937_64& engine() { return engine_; }

 private:
  uint64_t seed_;
  std::mt19937_64 engine_;
  std::normal_distribution<double> normal_;
};

}  // namespace longmap::core
