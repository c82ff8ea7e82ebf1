#include "shared/sim/texture.h"

#include <algorithm>
#include <cmath>

#include "shared/core/check.h"
#include "shared/sim/noise.h"

namespace longmap::sim {

MipTexture::MipTexture(int width, int height, std::vector<uint8_t> texels)
    : width_(width), height_(height) {
  LONGMAP_CHECK(IsPowerOfTwo(width) && IsPowerOfTwo(height), "texture sizes must be 2^n");
  LONGMAP_CHECK(texels.size() == static_cast<size_t>(width) * height, "texel count mismatch");
  levels_.push_back({width, height, 1.0f, std::move(texels)});
  // Box-filtered 2x2 reduction down to 1x1; a non-square texture keeps halving its long side.
  while (levels_.back().width > 1 || levels_.back().height > 1) {
    const Level& src = levels_.back();
    Level dst;
    dst.width = std::max(1, src.width / 2);
    dst.height = std::max(1, src.height / 2);
    dst.scale = 0.5f * src.scale;
    dst.texels.resize(static_cast<size_t>(dst.width) * dst.height);
    const int sx = src.width > 1 ? 2 : 1;
    const int sy = src.height > 1 ? 2 : 1;
    for (int y = 0; y < dst.height; ++y) {
      for (int x = 0; x < dst.width; ++x) {
        int sum = 0;
        for (int dy = 0; dy < sy; ++dy) {
          for (int dx = 0; dx < sx; ++dx) {
            sum += src.texels[static_cast<size_t>(y * sy + dy) * src.width + (x * sx + dx)];
          }
        }
        const int n = sx * sy;
        dst.texels[static_cast<size_t>(y) * dst.width + x] =
            static_cast<uint8_t>((sum + n / 2) / n);
      }
    }
    levels_.push_back(std::move(dst));
  }
}

size_t MipTexture::MemoryBytes() const {
  size_t bytes = 0;
  for (const Level& level : levels_) bytes += level.texels.size();
  return bytes;
}

float MipTexture::SampleLevel(int level, float u, float v) const {
  const Level& l = levels_[static_cast<size_t>(level)];
  // Texel centres sit at half-integers.
  const float x = u * l.scale - 0.5f;
  const float y = v * l.scale - 0.5f;
  const float fx = FastFloor(x);
  const float fy = FastFloor(y);
  const float tx = x - fx;
  const float ty = y - fy;
  const int mask_x = l.width - 1;
  const int mask_y = l.height - 1;
  const int x0 = static_cast<int>(fx) & mask_x;
  const int y0 = static_cast<int>(fy) & mask_y;
  const int x1 = (x0 + 1) & mask_x;
  const int y1 = (y0 + 1) & mask_y;
  const uint8_t* row0 = l.texels.data() + static_cast<size_t>(y0) * l.width;
  const uint8_t* row1 = l.texels.data() + static_cast<size_t>(y1) * l.width;
  const float a = row0[x0] + (row0[x1] - row0[x0]) * tx;
  const float b = row1[x0] + (row1[x1] - row1[x0]) * tx;
  return (a + (b - a) * ty) * (1.0f / 255.0f);
}

float MipTexture::SampleTrilinear(float u, float v, float footprint_texels) const {
  // The level whose texel matches the footprint: lambda = log2(footprint).
  const float lambda = footprint_texels > 1.0f ? FastLog2(footprint_texels) : 0.0f;
  const int max_level = levels() - 1;
  if (lambda >= static_cast<float>(max_level)) return SampleLevel(max_level, u, v);
  const int l0 = static_cast<int>(lambda);
  const float t = lambda - static_cast<float>(l0);
  const float a = SampleLevel(l0, u, v);
  if (t < 1e-3f) return a;
  return a + (SampleLevel(l0 + 1, u, v) - a) * t;
}

float MipTexture::Sample(float u, float v, float footprint_texels, float major_u, float major_v,
                         float anisotropy) const {
  if (anisotropy <= 1.5f) return SampleTrilinear(u, v, footprint_texels);
  // Footprint: width w = footprint_texels, length a * w along (major_u, major_v). n taps at
  // spacing a*w/n along the axis, each filtered over max(w, a*w/n).
  const int taps = std::min(kMaxAnisotropicTaps, static_cast<int>(std::ceil(anisotropy)));
  const float length = anisotropy * footprint_texels;
  const float step = length / static_cast<float>(taps);
  const float tap_footprint = std::max(footprint_texels, step);
  float sum = 0.0f;
  for (int k = 0; k < taps; ++k) {
    const float s = (static_cast<float>(k) + 0.5f) * step - 0.5f * length;
    sum += SampleTrilinear(u + s * major_u, v + s * major_v, tap_footprint);
  }
  return sum / static_cast<float>(taps);
}

}  // namespace longmap::sim
