#pragma once

// A grey texture with its mip-map chain, sampled with trilinear filtering and, at grazing
// angles, a few taps along the footprint's long axis (anisotropic filtering). Filtering by the
// pixel footprint matters more here than in a game: a tracker sees any aliasing as features that
// crawl and shimmer from frame to frame.
//
// Texture space: a texel (i, j) covers [i, i+1) x [j, j+1); the texture repeats (sizes are powers
// of two so wrapping is a mask).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace longmap::sim {

class MipTexture {
 public:
  MipTexture() = default;
  // `texels` is row-major, width x height, both powers of two; albedo 0..255 maps to 0..1.
  MipTexture(int width, int height, std::vector<uint8_t> texels);

  int width() const { return width_; }
  int height() const { return height_; }
  int levels() const { return static_cast<int>(levels_.size()); }
  // Bytes held by all levels.
  size_t MemoryBytes() const;
  const std::vector<uint8_t>& Level0() const { return levels_[0].texels; }

  // Albedo in [0, 1] at texel coordinates (u, v) of level 0, filtered over a footprint of
  // `footprint_texels` (the pixel's size on the surface, in level-0 texels). `major_u, major_v`
  // is the footprint's long axis (unit, texture space) and `anisotropy` >= 1 its length over its
  // width: with anisotropy a > 1 the filter takes ceil(a) (at most kMaxAnisotropicTaps)
  // trilinear taps along the axis, each over max(width, length / taps).
  float Sample(float u, float v, float footprint_texels, float major_u = 1.0f, float major_v = 0.0f,
               float anisotropy = 1.0f) const;

  // Bilinear at one mip level (level coordinates are level-0 coordinates / 2^level).
  float SampleLevel(int level, float u, float v) const;

 private:
  struct Level {
    int width = 0;
    int height = 0;
    float scale = 1.0f;  // 2^-level: level coordinates per level-0 coordinate
    std::vector<uint8_t> texels;
  };
  float SampleTrilinear(float u, float v, float footprint_texels) const;

  int width_ = 0;
  int height_ = 0;
  std::vector<Level> levels_;
};

// Taps of the anisotropic filter. Two halve the blur of a grazing surface (the street ahead, a
// facade along it) at twice the cost of a trilinear lookup; more cost more than they show.
constexpr int kMaxAnisotropicTaps = 2;

// True for 1, 2, 4, ...
constexpr bool IsPowerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }

}  // namespace longmap::sim
