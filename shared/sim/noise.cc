#include "shared/sim/noise.h"

namespace longmap::sim {
namespace {

// Quintic fade 6t^5 - 15t^4 + 10t^3: zero first and second derivative at 0 and 1 (Perlin 2002),
// so the noise has no visible lattice creases.
inline float Fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

inline float ToUnit(uint32_t h) { return static_cast<float>(h >> 8) * 0x1.0p-24f; }

inline float Lattice2(int32_t ix, int32_t iy, uint32_t seed) {
  return ToUnit(LatticeHash(ix, iy, 0, seed));
}

inline float Lattice3(int32_t ix, int32_t iy, int32_t iz, uint32_t seed) {
  return ToUnit(LatticeHash(ix, iy, iz, seed));
}

inline uint32_t Seed32(uint64_t seed) { return static_cast<uint32_t>(seed ^ (seed >> 32)); }

inline float Lerp(float a, float b, float t) { return a + (b - a) * t; }

}  // namespace

float ValueNoise2(float x, float y, uint64_t seed) {
  const float fx = FastFloor(x);
  const float fy = FastFloor(y);
  const auto ix = static_cast<int32_t>(fx);
  const auto iy = static_cast<int32_t>(fy);
  const uint32_t s = Seed32(seed);
  const float tx = Fade(x - fx);
  const float ty = Fade(y - fy);
  const float a = Lerp(Lattice2(ix, iy, s), Lattice2(ix + 1, iy, s), tx);
  const float b = Lerp(Lattice2(ix, iy + 1, s), Lattice2(ix + 1, iy + 1, s), tx);
  return Lerp(a, b, ty);
}

float FractalNoise2(float x, float y, int octaves, float gain, uint64_t seed) {
  float sum = 0.0f;
  float norm = 0.0f;
  float amplitude = 1.0f;
  for (int o = 0; o < octaves; ++o) {
    // Octave seeds by a Weyl step: cheap, and distinct for every octave.
    sum +=
        amplitude * ValueNoise2(x, y, seed + 0x9E3779B97F4A7C15ull * static_cast<uint64_t>(o + 1));
    norm += amplitude;
    amplitude *= gain;
    // Rotating each octave a little hides the axis-aligned lattice of value noise.
    const float xr = 1.6f * x + 1.2f * y;
    const float yr = -1.2f * x + 1.6f * y;
    x = xr;
    y = yr;
  }
  return sum / norm;
}

float ValueNoise3(float x, float y, float z, uint64_t seed) {
  const float fx = FastFloor(x);
  const float fy = FastFloor(y);
  const float fz = FastFloor(z);
  const auto ix = static_cast<int32_t>(fx);
  const auto iy = static_cast<int32_t>(fy);
  const auto iz = static_cast<int32_t>(fz);
  const uint32_t s = Seed32(seed);
  const float tx = Fade(x - fx);
  const float ty = Fade(y - fy);
  const float tz = Fade(z - fz);
  float c[2];
  for (int k = 0; k < 2; ++k) {
    const float a = Lerp(Lattice3(ix, iy, iz + k, s), Lattice3(ix + 1, iy, iz + k, s), tx);
    const float b = Lerp(Lattice3(ix, iy + 1, iz + k, s), Lattice3(ix + 1, iy + 1, iz + k, s), tx);
    c[k] = Lerp(a, b, ty);
  }
  return Lerp(c[0], c[1], tz);
}

}  // namespace longmap::sim
