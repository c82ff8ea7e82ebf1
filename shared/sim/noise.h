#pragma once

// Deterministic randomness for the simulator. Everything random in a simulated dataset derives
// from the user's seed through these counter-based hashes, so the output does not depend on the
// order in which threads visit pixels or textures: the same arguments give the same bytes.

#include <cmath>
#include <cstdint>

namespace longmap::sim {

// SplitMix64's finalizer: a bijective 64-bit mix with full avalanche (Steele et al. 2014).
constexpr uint64_t Mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Hash of a key sequence: Hash(seed, a, b, ...) changes completely when any argument changes.
constexpr uint64_t Hash(uint64_t seed) { return Mix64(seed); }
template <typename... Rest>
constexpr uint64_t Hash(uint64_t seed, uint64_t first, Rest... rest) {
  return Hash(Mix64(seed ^ Mix64(first + 0x632BE59BD9B4E019ull)), static_cast<uint64_t>(rest)...);
}

// Uniform in [0, 1) from the top 53 bits of a hash.
constexpr double HashToUnit(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }
// Uniform in [0, 1) as float, from the top 24 bits (for per-texel and per-pixel work).
constexpr float HashToUnitF(uint64_t h) { return static_cast<float>(h >> 40) * 0x1.0p-24f; }

// A small sequential generator for the places where a stream is natural (IMU noise, layout).
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(Mix64(seed)) {}
  uint64_t NextU64() { return Mix64(state_++); }
  double Uniform() { return HashToUnit(NextU64()); }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Integer in [lo, hi].
  int UniformInt(int lo, int hi) {
    return lo + static_cast<int>(Uniform() * static_cast<double>(hi - lo + 1));
  }
  bool Bernoulli(double p) { return Uniform() < p; }
  // Standard normal by Box-Muller (exact, unlike sums of uniforms: the IMU noise statistics are
  // tested against the configured densities).
  double Gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = Uniform();
    while (u1 <= 0.0) u1 = Uniform();
    const double u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }

 private:
  uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// A cheap 32-bit hash of lattice coordinates for noise (the lowbias32 finalizer of Wellons'
// hash-prospector): noise needs 4 to 8 lattice values per evaluation, and millions of texels.
constexpr uint32_t LatticeHash(int32_t x, int32_t y, int32_t z, uint32_t seed) {
  uint32_t h = seed ^ (static_cast<uint32_t>(x) * 0x8DA6B343u) ^
               (static_cast<uint32_t>(y) * 0xD8163841u) ^ (static_cast<uint32_t>(z) * 0xCB1AB31Fu);
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

// floor() for the hot loops: without SSE4.1 (the x86-64 baseline we build for) std::floor is a
// library call. Exact for |x| < 2^31.
inline float FastFloor(float x) {
  const auto i = static_cast<float>(static_cast<int32_t>(x));
  return i > x ? i - 1.0f : i;
}

// log2 for x > 0 to ~5e-3 (plenty for choosing mip levels): the exponent plus a quadratic in
// the mantissa.
inline float FastLog2(float x) {
  uint32_t bits;
  __builtin_memcpy(&bits, &x, sizeof(bits));
  const auto exponent = static_cast<float>(static_cast<int32_t>((bits >> 23) & 0xFF) - 127);
  bits = (bits & 0x007FFFFFu) | 0x3F800000u;
  float m;
  __builtin_memcpy(&m, &bits, sizeof(m));  // mantissa in [1, 2)
  return exponent + (-0.34484843f * m + 2.02466578f) * m - 1.67487759f;
}

// Value noise on the integer lattice, quintic-interpolated (C2), in [0, 1]. x, y in lattice units.
float ValueNoise2(float x, float y, uint64_t seed);
// Sum of `octaves` value-noise octaves, each at twice the frequency and `gain` times the amplitude
// of the previous one; normalized to [0, 1]. x, y in units of the coarsest octave.
float FractalNoise2(float x, float y, int octaves, float gain, uint64_t seed);
// Value noise on a 3D lattice (for the sky, as a function of the view direction), in [0, 1].
float ValueNoise3(float x, float y, float z, uint64_t seed);

}  // namespace longmap::sim
