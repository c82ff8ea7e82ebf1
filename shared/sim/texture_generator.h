#pragma once

// Procedural textures of a city, deterministic per seed: facades (brick, plaster, panels, stone,
// concrete; windows with frames, mullions, sills, blinds and curtains; shop fronts, doors,
// drainpipes, grime, tags), posters and shop signs (the surfaces that change between sessions),
// and the small materials of clutter. Real street images give a FAST/BRISK detector corners at
// every scale (brick joints at a few metres, window frames at tens of metres); so must these.
//
// A Canvas is drawn in metres with y up (row 0 at the bottom) and becomes a MipTexture. Patterns
// with edges finer than a texel are supersampled 2x2 when drawn, so the textures are not aliased
// before the renderer's filtering even starts.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "shared/sim/texture.h"

namespace longmap::sim {

class Canvas {
 public:
  // A width_m x height_m surface with texels of about texel_m (sizes rounded to powers of two).
  Canvas(double width_m, double height_m, double texel_m);

  int width() const { return width_; }
  int height() const { return height_; }
  double texels_per_m_u() const { return tpm_u_; }
  double texels_per_m_v() const { return tpm_v_; }
  float& at(int i, int j) { return texels_[static_cast<size_t>(j) * width_ + i]; }
  // Texel centre in metres.
  double X(int i) const { return (i + 0.5) / tpm_u_; }
  double Y(int j) const { return (j + 0.5) / tpm_v_; }

  // Sets the rectangle [x0, x1] x [y0, y1] (m) to `value`, with partial coverage at its borders
  // blended (so a 1.5-texel frame is a grey line, not a jagged one).
  void FillRect(double x0, double y0, double x1, double y1, float value);
  // Multiplies the rectangle by `factor` (shadows under sills, grime), with coverage blending.
  void ScaleRect(double x0, double y0, double x1, double y1, float factor);
  // An ellipse with centre (cx, cy), radii (rx, ry), blended at its border.
  // `alpha` < 1 blends the ellipse in partially (stains).
  void FillEllipse(double cx, double cy, double rx, double ry, float value, float alpha = 1.0f);
  // Adds amplitude * (fractal noise - 0.5) over the whole canvas; scale_m is the coarsest octave.
  void AddNoise(double scale_m, int octaves, float amplitude, uint64_t seed);
  // Per-texel grain: uniform in [-amplitude, amplitude].
  void AddGrain(float amplitude, uint64_t seed);

  // Clamped to [0, 1] and quantized.
  MipTexture ToTexture() const;

 private:
  // Coverage of [a0, a1] over texel k of size 1 / tpm on one axis.
  template <typename Fn>
  void ForRect(double x0, double y0, double x1, double y1, Fn&& fn);

  int width_;
  int height_;
  double tpm_u_;
  double tpm_v_;
  std::vector<float> texels_;
};

// Fractal noise over a canvas, evaluated on a lattice of every k-th texel (k a third of the finest
// octave's wavelength) and interpolated bilinearly: smooth noise does not need an evaluation per
// texel, and noise dominates the cost of generating a city.
class CoarseNoise {
 public:
  // Noise of the canvas point (origin + texel centre) / scale_m.
  CoarseNoise(const Canvas& canvas, double scale_m, int octaves, uint64_t seed,
              double origin_x_m = 0.0, double origin_y_m = 0.0);
  // In [0, 1] at texel (i, j).
  float At(int i, int j) const {
    const int ci = i / step_, cj = j / step_;
    const float tx = static_cast<float>(i - ci * step_) * inv_step_;
    const float ty = static_cast<float>(j - cj * step_) * inv_step_;
    const float* r0 = &values_[static_cast<size_t>(cj) * cols_ + ci];
    const float* r1 = r0 + cols_;
    const float a = r0[0] + (r0[1] - r0[0]) * tx;
    const float b = r1[0] + (r1[1] - r1[0]) * tx;
    return a + (b - a) * ty;
  }

 private:
  int step_ = 1;
  float inv_step_ = 1.0f;
  int cols_ = 0;
  std::vector<float> values_;
};

enum class WallStyle { kBrick, kPlaster, kPanels, kStone, kConcrete };

struct FacadeSpec {
  double width_m = 10.0;
  double height_m = 12.0;
  double texel_m = 0.02;
  bool shop_front = true;       // a glazed ground floor (else doors and windows)
  double ground_floor_m = 4.0;  // height of the ground floor; a shop's glass ends 1 m below
  WallStyle style = WallStyle::kBrick;
};

// The facade texture; (0, 0) is its bottom-left corner at street level.
Canvas MakeFacade(const FacadeSpec& spec, uint64_t seed);
// A poster or sign of the given size: background, shapes, lines of glyph-like marks, a border.
Canvas MakePoster(double width_m, double height_m, double texel_m, uint64_t seed);
Canvas MakeShopSign(double width_m, double height_m, double texel_m, uint64_t seed);

// Small tiling materials (world-mapped, repeat every size_m).
enum class SurfaceKind { kPlaster, kRoof, kCrate, kMetal, kPole };
Canvas MakeSurface(SurfaceKind kind, double size_m, double texel_m, uint64_t seed);

// The power of two nearest to n in log scale, at least 8 and at most max_size.
int PowerOfTwoNear(double n, int max_size = 8192);

}  // namespace longmap::sim
