#include "shared/sim/texture_generator.h"

#include <algorithm>
#include <cmath>

#include "shared/core/check.h"
#include "shared/sim/noise.h"

namespace longmap::sim {
namespace {

// A pattern value averaged over 2x2 sub-texel positions: a box prefilter for the hard edges of
// bricks, joints and rivets, which are often thinner than a texel.
template <typename Pattern>
void FillPattern(Canvas* c, Pattern&& pattern) {
  const double hu = 0.25 / c->texels_per_m_u();
  const double hv = 0.25 / c->texels_per_m_v();
  for (int j = 0; j < c->height(); ++j) {
    const double y = c->Y(j);
    for (int i = 0; i < c->width(); ++i) {
      const double x = c->X(i);
      c->at(i, j) = 0.25f * (pattern(x - hu, y - hv) + pattern(x + hu, y - hv) +
                             pattern(x - hu, y + hv) + pattern(x + hu, y + hv));
    }
  }
}

float Unit(uint64_t seed, int64_t a, int64_t b) {
  return HashToUnitF(Hash(seed, static_cast<uint64_t>(a), static_cast<uint64_t>(b)));
}

// Glass: dark, with soft reflections (of the street across) and a vertical sky gradient.
void FillGlass(Canvas* c, double x0, double y0, double x1, double y1, float tone, uint64_t seed) {
  const double height = std::max(1e-3, y1 - y0);
  const double shift = 10.0 * HashToUnit(Hash(seed, 1));
  for (int j = std::max(0, static_cast<int>(y0 * c->texels_per_m_v()));
       j < std::min(c->height(), static_cast<int>(std::ceil(y1 * c->texels_per_m_v()))); ++j) {
    for (int i = std::max(0, static_cast<int>(x0 * c->texels_per_m_u()));
         i < std::min(c->width(), static_cast<int>(std::ceil(x1 * c->texels_per_m_u()))); ++i) {
      const double x = c->X(i);
      const double y = c->Y(j);
      if (x < x0 || x > x1 || y < y0 || y > y1) continue;
      const float reflection = FractalNoise2(static_cast<float>((x + shift) / 0.8),
                                             static_cast<float>(y / 0.5), 3, 0.5f, seed);
      c->at(i, j) =
          tone + 0.22f * (reflection - 0.5f) + 0.12f * static_cast<float>((y - y0) / height);
    }
  }
}

// Blinds, curtains or nothing behind a window pane.
void FillWindowInterior(Canvas* c, double x0, double y0, double x1, double y1, int kind,
                        float glass_tone, uint64_t seed) {
  FillGlass(c, x0, y0, x1, y1, glass_tone, seed);
  if (kind == 2) {  // blinds pulled part way down, slats 7 cm
    const double bottom = y1 - (y1 - y0) * (0.3 + 0.6 * HashToUnit(Hash(seed, 7)));
    const float tone = 0.55f + 0.3f * HashToUnitF(Hash(seed, 8));
    for (double y = y1 - 0.07; y > bottom; y -= 0.07) {
      c->FillRect(x0, y, x1, y + 0.05, tone);
      c->FillRect(x0, y + 0.05, x1, y + 0.07, tone * 0.7f);
    }
  } else if (kind == 3) {  // curtains at both sides, folds every 12 cm
    const double w = (x1 - x0) * (0.2 + 0.15 * HashToUnit(Hash(seed, 9)));
    const float tone = 0.4f + 0.45f * HashToUnitF(Hash(seed, 10));
    for (double x = x0; x < x0 + w; x += 0.06) {
      c->FillRect(x, y0, std::min(x + 0.06, x0 + w), y1,
                  (static_cast<int>((x - x0) / 0.06) % 2) ? tone : tone * 0.8f);
    }
    for (double x = x1 - w; x < x1; x += 0.06) {
      c->FillRect(x, y0, std::min(x + 0.06, x1), y1,
                  (static_cast<int>((x - x1) / 0.06) % 2) ? tone : tone * 0.8f);
    }
  } else if (kind == 4) {  // a plant, a lamp: a bright blob inside
    c->FillEllipse(0.5 * (x0 + x1), y0 + 0.3 * (y1 - y0), 0.2 * (x1 - x0), 0.2 * (y1 - y0), 0.75f);
  }
}

struct WallTone {
  float base;
  float joint;
};

void FillWall(Canvas* c, WallStyle style, const WallTone& tone, uint64_t seed) {
  switch (style) {
    case WallStyle::kBrick: {
      constexpr double kRow = 0.085, kMortar = 0.016, kLength = 0.25;
      FillPattern(c, [&](double x, double y) {
        const double row = std::floor(y / kRow);
        const double offset = (static_cast<int64_t>(row) & 1) ? 0.5 * kLength : 0.0;
        const double col = std::floor((x + offset) / kLength);
        const double lx = x + offset - col * kLength;
        const double ly = y - row * kRow;
        if (lx < kMortar || ly < kMortar) return tone.joint;
        return tone.base +
               0.22f * (Unit(seed, static_cast<int64_t>(col), static_cast<int64_t>(row)) - 0.5f);
      });
      break;
    }
    case WallStyle::kPlaster:
      FillPattern(c, [&](double, double) { return tone.base; });
      break;
    case WallStyle::kPanels: {
      const double pw = 1.0 + 0.6 * HashToUnit(Hash(seed, 21));
      const double ph = 0.6 + 0.4 * HashToUnit(Hash(seed, 22));
      FillPattern(c, [&](double x, double y) {
        const double col = std::floor(x / pw);
        const double row = std::floor(y / ph);
        const double lx = x - col * pw;
        const double ly = y - row * ph;
        if (lx < 0.025 || ly < 0.025) return tone.joint;
        // Rivets 7 cm in from each panel corner.
        const double rx = std::min(std::abs(lx - 0.07), std::abs(lx - (pw - 0.045)));
        const double ry = std::min(std::abs(ly - 0.07), std::abs(ly - (ph - 0.045)));
        if (rx * rx + ry * ry < 0.02 * 0.02) return tone.joint * 0.8f;
        return tone.base +
               0.14f * (Unit(seed, static_cast<int64_t>(col), static_cast<int64_t>(row)) - 0.5f);
      });
      break;
    }
    case WallStyle::kStone: {
      const double row_h = 0.3 + 0.15 * HashToUnit(Hash(seed, 23));
      FillPattern(c, [&](double x, double y) {
        const double row = std::floor(y / row_h);
        const auto irow = static_cast<int64_t>(row);
        const double bw = 0.45 + 0.45 * Unit(seed, irow, 99);
        const double offset = bw * Unit(seed, irow, 98);
        const double col = std::floor((x + offset) / bw);
        const double lx = x + offset - col * bw;
        const double ly = y - row * row_h;
        if (lx < 0.022 || ly < 0.022) return tone.joint;
        return tone.base + 0.2f * (Unit(seed, static_cast<int64_t>(col), irow) - 0.5f);
      });
      break;
    }
    case WallStyle::kConcrete: {
      FillPattern(c, [&](double x, double y) {
        const double lx = x - 2.4 * std::floor(x / 2.4);
        const double ly = y - 1.2 * std::floor(y / 1.2);
        if (lx < 0.018 || ly < 0.018) return tone.joint;
        // Form-tie holes on a 0.6 m grid.
        const double hx = x - 0.6 * std::floor(x / 0.6) - 0.3;
        const double hy = y - 0.6 * std::floor(y / 0.6) - 0.3;
        if (hx * hx + hy * hy < 0.016 * 0.016) return tone.joint * 0.6f;
        return tone.base;
      });
      break;
    }
  }
}

// A door: frame, leaf with inset panels, handle.
void DrawDoor(Canvas* c, double x0, double width, double height, Rng* rng) {
  const float frame = rng->Bernoulli(0.5) ? 0.12f : 0.8f;
  const float leaf = static_cast<float>(rng->Uniform(0.15, 0.7));
  c->FillRect(x0, 0.0, x0 + width, height, frame);
  c->FillRect(x0 + 0.07, 0.0, x0 + width - 0.07, height - 0.07, leaf);
  const int panels = rng->UniformInt(2, 4);
  const double ph = (height - 0.3) / panels;
  for (int k = 0; k < panels; ++k) {
    const double y = 0.15 + k * ph;
    c->FillRect(x0 + 0.18, y + 0.05, x0 + width - 0.18, y + ph - 0.05, leaf * 0.75f);
    c->FillRect(x0 + 0.21, y + 0.08, x0 + width - 0.21, y + ph - 0.08, leaf);
  }
  c->FillRect(x0 + width - 0.2, 1.0, x0 + width - 0.12, 1.12, 0.9f - leaf);
}

}  // namespace

int PowerOfTwoNear(double n, int max_size) {
  const int e = static_cast<int>(std::lround(std::log2(std::max(n, 1.0))));
  return std::clamp(1 << std::clamp(e, 0, 30), 8, max_size);
}

Canvas::Canvas(double width_m, double height_m, double texel_m) {
  LONGMAP_CHECK(width_m > 0.0 && height_m > 0.0 && texel_m > 0.0, "bad canvas size");
  width_ = PowerOfTwoNear(width_m / texel_m);
  height_ = PowerOfTwoNear(height_m / texel_m);
  tpm_u_ = width_ / width_m;
  tpm_v_ = height_ / height_m;
  texels_.assign(static_cast<size_t>(width_) * height_, 0.5f);
}

template <typename Fn>
void Canvas::ForRect(double x0, double y0, double x1, double y1, Fn&& fn) {
  const double a0 = x0 * tpm_u_, a1 = x1 * tpm_u_;
  const double b0 = y0 * tpm_v_, b1 = y1 * tpm_v_;
  if (a1 <= a0 || b1 <= b0) return;
  const int i0 = std::max(0, static_cast<int>(std::floor(a0)));
  const int i1 = std::min(width_ - 1, static_cast<int>(std::ceil(a1)) - 1);
  const int j0 = std::max(0, static_cast<int>(std::floor(b0)));
  const int j1 = std::min(height_ - 1, static_cast<int>(std::ceil(b1)) - 1);
  for (int j = j0; j <= j1; ++j) {
    const double cy = std::min(j + 1.0, b1) - std::max(static_cast<double>(j), b0);
    for (int i = i0; i <= i1; ++i) {
      const double cx = std::min(i + 1.0, a1) - std::max(static_cast<double>(i), a0);
      fn(at(i, j), static_cast<float>(cx * cy));
    }
  }
}

void Canvas::FillRect(double x0, double y0, double x1, double y1, float value) {
  ForRect(x0, y0, x1, y1, [value](float& t, float c) { t += (value - t) * c; });
}

void Canvas::ScaleRect(double x0, double y0, double x1, double y1, float factor) {
  ForRect(x0, y0, x1, y1, [factor](float& t, float c) { t *= 1.0f + (factor - 1.0f) * c; });
}

void Canvas::FillEllipse(double cx, double cy, double rx, double ry, float value, float alpha) {
  const int i0 = std::max(0, static_cast<int>((cx - rx) * tpm_u_) - 1);
  const int i1 = std::min(width_ - 1, static_cast<int>((cx + rx) * tpm_u_) + 1);
  const int j0 = std::max(0, static_cast<int>((cy - ry) * tpm_v_) - 1);
  const int j1 = std::min(height_ - 1, static_cast<int>((cy + ry) * tpm_v_) + 1);
  // Coverage from the signed distance in texels, over a one-texel ramp.
  const double texel = 1.0 / std::max(tpm_u_, tpm_v_);
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      const double dx = (X(i) - cx) / rx;
      const double dy = (Y(j) - cy) / ry;
      const double r = std::sqrt(dx * dx + dy * dy);
      const double distance = (r - 1.0) * std::min(rx, ry) / texel;
      const float coverage = alpha * static_cast<float>(std::clamp(0.5 - distance, 0.0, 1.0));
      if (coverage > 0.0f) at(i, j) += (value - at(i, j)) * coverage;
    }
  }
}

CoarseNoise::CoarseNoise(const Canvas& canvas, double scale_m, int octaves, uint64_t seed,
                         double origin_x_m, double origin_y_m) {
  const double finest_texels = scale_m / std::pow(2.0, octaves - 1) *
                               std::min(canvas.texels_per_m_u(), canvas.texels_per_m_v());
  step_ = std::clamp(static_cast<int>(finest_texels / 3.0), 1, 32);
  inv_step_ = 1.0f / static_cast<float>(step_);
  cols_ = canvas.width() / step_ + 2;
  const int rows = canvas.height() / step_ + 2;
  values_.resize(static_cast<size_t>(cols_) * rows);
  for (int r = 0; r < rows; ++r) {
    const auto y =
        static_cast<float>((origin_y_m + (r * step_ + 0.5) / canvas.texels_per_m_v()) / scale_m);
    for (int c = 0; c < cols_; ++c) {
      const auto x =
          static_cast<float>((origin_x_m + (c * step_ + 0.5) / canvas.texels_per_m_u()) / scale_m);
      values_[static_cast<size_t>(r) * cols_ + c] = FractalNoise2(x, y, octaves, 0.5f, seed);
    }
  }
}

void Canvas::AddNoise(double scale_m, int octaves, float amplitude, uint64_t seed) {
  const CoarseNoise noise(*this, scale_m, octaves, seed);
  for (int j = 0; j < height_; ++j) {
    for (int i = 0; i < width_; ++i) at(i, j) += amplitude * (noise.At(i, j) - 0.5f);
  }
}

void Canvas::AddGrain(float amplitude, uint64_t seed) {
  for (size_t k = 0; k < texels_.size(); ++k) {
    texels_[k] += amplitude * (2.0f * HashToUnitF(Hash(seed, k)) - 1.0f);
  }
}

MipTexture Canvas::ToTexture() const {
  std::vector<uint8_t> texels(texels_.size());
  for (size_t k = 0; k < texels_.size(); ++k) {
    texels[k] = static_cast<uint8_t>(std::lround(255.0f * std::clamp(texels_[k], 0.0f, 1.0f)));
  }
  return MipTexture(width_, height_, std::move(texels));
}

Canvas MakeFacade(const FacadeSpec& spec, uint64_t seed) {
  Rng rng(seed);
  const double W = spec.width_m;
  const double H = spec.height_m;
  Canvas c(W, H, spec.texel_m);

  // Wall.
  WallTone tone;
  switch (spec.style) {
    case WallStyle::kBrick:
      tone.base = static_cast<float>(rng.Uniform(0.3, 0.55));
      tone.joint = tone.base + static_cast<float>(rng.Bernoulli(0.5) ? 0.25 : -0.18);
      break;
    case WallStyle::kPlaster:
      tone.base = static_cast<float>(rng.Uniform(0.5, 0.85));
      tone.joint = tone.base;
      break;
    case WallStyle::kPanels:
      tone.base = static_cast<float>(rng.Uniform(0.35, 0.8));
      tone.joint = tone.base - 0.3f;
      break;
    case WallStyle::kStone:
      tone.base = static_cast<float>(rng.Uniform(0.45, 0.75));
      tone.joint = tone.base - 0.2f;
      break;
    case WallStyle::kConcrete:
      tone.base = static_cast<float>(rng.Uniform(0.45, 0.65));
      tone.joint = tone.base - 0.22f;
      break;
  }
  FillWall(&c, spec.style, tone, Hash(seed, 1));
  const bool smooth = spec.style == WallStyle::kPlaster || spec.style == WallStyle::kConcrete;
  c.AddNoise(1.5, 4, smooth ? 0.22f : 0.1f, Hash(seed, 2));
  c.AddNoise(0.12, 3, smooth ? 0.1f : 0.06f, Hash(seed, 3));

  // Storeys.
  const double ground_floor = spec.ground_floor_m;
  const double floor_h = rng.Uniform(2.9, 3.5);
  const int floors = std::max(0, static_cast<int>((H - ground_floor - 0.6) / floor_h));
  const double spacing = rng.Uniform(2.2, 3.4);
  const double ww = rng.Uniform(0.9, std::min(1.6, spacing - 0.6));
  const double wh = rng.Uniform(1.2, std::min(1.9, floor_h - 1.0));
  const int cols = std::max(1, static_cast<int>((W - 0.8) / spacing));
  const double margin = 0.5 * (W - cols * spacing);
  const float frame = rng.Bernoulli(0.6) ? static_cast<float>(rng.Uniform(0.75, 0.92))
                                         : static_cast<float>(rng.Uniform(0.08, 0.2));
  const float glass = static_cast<float>(rng.Uniform(0.1, 0.3));
  const bool shutters = spec.style != WallStyle::kPanels && rng.Bernoulli(0.3);
  const float shutter_tone = static_cast<float>(rng.Uniform(0.25, 0.65));
  const bool bands = spec.style != WallStyle::kBrick && rng.Bernoulli(0.6);
  const float sill = static_cast<float>(rng.Uniform(0.7, 0.9));

  if (bands) {
    for (int f = 0; f <= floors; ++f) {
      const double y = ground_floor + f * floor_h;
      if (y > H - 0.7) break;
      c.FillRect(0.0, y - 0.09, W, y + 0.09, std::min(1.0f, tone.base + 0.18f));
      c.ScaleRect(0.0, y - 0.15, W, y - 0.09, 0.7f);
    }
  }
  // Roof cornice.
  c.FillRect(0.0, H - 0.5, W, H - 0.32, 0.18f);
  c.FillRect(0.0, H - 0.32, W, H, std::min(1.0f, tone.base + 0.15f));

  for (int f = 1; f <= floors; ++f) {
    const double y0 = ground_floor + (f - 1) * floor_h + 0.9;
    const double y1 = y0 + wh;
    if (y1 > H - 0.6) break;
    for (int k = 0; k < cols; ++k) {
      const uint64_t wseed = Hash(seed, 100 + static_cast<uint64_t>(f), static_cast<uint64_t>(k));
      const double xc = margin + (k + 0.5) * spacing;
      const double x0 = xc - 0.5 * ww;
      const double x1 = xc + 0.5 * ww;
      if (spec.style == WallStyle::kBrick || spec.style == WallStyle::kStone) {
        c.FillRect(x0 - 0.08, y1, x1 + 0.08, y1 + 0.13, std::min(1.0f, tone.base + 0.2f));
      }
      if (shutters) {
        for (const double sx : {x0 - 0.5 * ww, x1}) {
          c.FillRect(sx, y0, sx + 0.5 * ww, y1, shutter_tone);
          for (double y = y0 + 0.06; y < y1 - 0.04; y += 0.06) {
            c.FillRect(sx + 0.04, y, sx + 0.5 * ww - 0.04, y + 0.02, shutter_tone * 0.65f);
          }
        }
      }
      c.FillRect(x0, y0, x1, y1, frame);
      const int kind = static_cast<int>(HashToUnit(Hash(wseed, 1)) * 5.0);
      FillWindowInterior(&c, x0 + 0.07, y0 + 0.07, x1 - 0.07, y1 - 0.07, kind, glass, wseed);
      // Recessed pane: the reveal's shadow along the top.
      c.ScaleRect(x0 + 0.07, y1 - 0.16, x1 - 0.07, y1 - 0.07, 0.6f);
      c.FillRect(xc - 0.03, y0 + 0.07, xc + 0.03, y1 - 0.07, frame);
      if (kind == 1) c.FillRect(x0 + 0.07, y0 + 0.65 * wh, x1 - 0.07, y0 + 0.65 * wh + 0.05, frame);
      c.FillRect(x0 - 0.08, y0 - 0.07, x1 + 0.08, y0, sill);
      c.ScaleRect(x0 - 0.08, y0 - 0.16, x1 + 0.08, y0 - 0.07, 0.72f);
      // Rain streaks below the sill.
      c.ScaleRect(x0, y0 - 1.2, x1, y0 - 0.16, 0.93f);
    }
  }

  // Ground floor.
  if (spec.shop_front) {
    const float shop_frame = rng.Bernoulli(0.5) ? 0.1f : 0.7f;
    const double top = ground_floor - 1.0;
    c.FillRect(0.3, 0.0, W - 0.3, 0.45, static_cast<float>(rng.Uniform(0.2, 0.4)));
    for (double x = 0.3; x < W - 0.3; x += 0.3) c.FillRect(x, 0.0, x + 0.015, 0.45, 0.12f);
    c.FillRect(0.3, 0.45, W - 0.3, top, shop_frame);
    double x = 0.38;
    int pane = 0;
    const int door_pane = rng.UniformInt(0, 2);
    while (x < W - 0.5) {
      const double pw = std::min(rng.Uniform(1.4, 2.6), W - 0.38 - x);
      if (pw < 0.6) break;
      const uint64_t pseed = Hash(seed, 500 + static_cast<uint64_t>(pane));
      if (pane == door_pane && pw > 1.2) {
        DrawDoor(&c, x + 0.1, 1.0, 2.3, &rng);
        FillGlass(&c, x + 0.25, 0.5, x + 0.95, 2.1, glass, pseed);
        FillGlass(&c, x + 1.2, 0.53, x + pw - 0.08, top - 0.08, glass, pseed);
      } else {
        FillGlass(&c, x, 0.53, x + pw - 0.08, top - 0.08, glass, pseed);
        // Goods behind the glass: shelves and boxes.
        Rng goods(Hash(pseed, 2));
        for (int g = 0; g < 8; ++g) {
          const double gx = x + goods.Uniform(0.1, pw - 0.3);
          const double gy = goods.Uniform(0.6, top - 0.5);
          c.FillRect(gx, gy, gx + goods.Uniform(0.1, 0.35), gy + goods.Uniform(0.1, 0.4),
                     static_cast<float>(goods.Uniform(0.2, 0.8)));
        }
        c.FillRect(x, 1.2, x + pw - 0.08, 1.23, shop_frame * 0.8f + 0.1f);
      }
      x += pw;
      ++pane;
    }
    // Awning shadow above the glass.
    c.ScaleRect(0.3, top, W - 0.3, top + 0.3, 0.65f);
  } else {
    c.ScaleRect(0.0, 0.0, W, 0.35, 0.7f);
    const double door_x = rng.Uniform(0.5, std::max(0.6, W - 1.7));
    DrawDoor(&c, door_x, 1.1, 2.35, &rng);
    for (int k = 0; k < cols; ++k) {
      const double xc = margin + (k + 0.5) * spacing;
      if (std::abs(xc - (door_x + 0.55)) < 0.5 * ww + 0.7) continue;
      const double x0 = xc - 0.5 * ww, x1 = xc + 0.5 * ww;
      c.FillRect(x0, 1.0, x1, 1.0 + wh, frame);
      FillWindowInterior(&c, x0 + 0.07, 1.07, x1 - 0.07, 0.93 + wh, 2 + k % 2, glass,
                         Hash(seed, 900 + static_cast<uint64_t>(k)));
      c.FillRect(x0 - 0.08, 0.93, x1 + 0.08, 1.0, sill);
      // Bars on ground-floor windows.
      for (double bx = x0 + 0.15; bx < x1 - 0.1; bx += 0.15)
        c.FillRect(bx, 1.07, bx + 0.02, 0.93 + wh, 0.1f);
    }
  }

  // Drainpipe with brackets.
  if (rng.Bernoulli(0.6)) {
    const double xp = rng.Bernoulli(0.5) ? 0.2 : W - 0.32;
    const float pipe = static_cast<float>(rng.Uniform(0.15, 0.4));
    c.FillRect(xp, 0.0, xp + 0.1, H - 0.35, pipe);
    c.FillRect(xp + 0.06, 0.0, xp + 0.08, H - 0.35, pipe + 0.2f);
    for (double y = 1.0; y < H - 0.5; y += 2.0) c.FillRect(xp - 0.03, y, xp + 0.13, y + 0.05, 0.1f);
  }
  // Tags: strokes of overlapping blots near the ground.
  const int tags = rng.UniformInt(0, 3);
  for (int t = 0; t < tags; ++t) {
    double tx = rng.Uniform(0.5, W - 0.5);
    double ty = rng.Uniform(0.4, 1.8);
    const float ink = rng.Bernoulli(0.5) ? 0.05f : 0.95f;
    const int blots = rng.UniformInt(8, 20);
    for (int b = 0; b < blots; ++b) {
      c.FillEllipse(tx, ty, rng.Uniform(0.02, 0.06), rng.Uniform(0.02, 0.06), ink);
      tx += rng.Uniform(-0.08, 0.12);
      ty += rng.Uniform(-0.08, 0.08);
    }
  }

  // Grime: large-scale multiplicative dirt, darker towards the street.
  const CoarseNoise grime(c, 3.0, 3, Hash(seed, 4));
  for (int j = 0; j < c.height(); ++j) {
    const double y = c.Y(j);
    const float base = y < 0.6 ? static_cast<float>(0.8 + 0.33 * y) : 1.0f;
    for (int i = 0; i < c.width(); ++i) c.at(i, j) *= base * (0.8f + 0.4f * grime.At(i, j));
  }
  c.AddGrain(0.035f, Hash(seed, 5));
  return c;
}

Canvas MakePoster(double width_m, double height_m, double texel_m, uint64_t seed) {
  Rng rng(seed);
  Canvas c(width_m, height_m, texel_m);
  const float bg = static_cast<float>(rng.Uniform(0.05, 0.95));
  c.FillRect(0.0, 0.0, width_m, height_m, bg);
  const int shapes = rng.UniformInt(2, 6);
  for (int s = 0; s < shapes; ++s) {
    const float tone = static_cast<float>(rng.Uniform(0.0, 1.0));
    const double cx = rng.Uniform(0.0, width_m), cy = rng.Uniform(0.3 * height_m, height_m);
    const double r = rng.Uniform(0.05, 0.35) * width_m;
    if (rng.Bernoulli(0.5)) {
      c.FillEllipse(cx, cy, r, r * rng.Uniform(0.5, 1.5), tone);
    } else {
      c.FillRect(cx - r, cy - r * 0.6, cx + r, cy + r * 0.6, tone);
    }
  }
  // Lines of text: glyph-like marks of a line's height, words separated by gaps.
  const float ink = bg > 0.5f ? 0.05f : 0.95f;
  const int lines = rng.UniformInt(2, 6);
  double y = rng.Uniform(0.05, 0.2) * height_m;
  for (int l = 0; l < lines && y < 0.9 * height_m; ++l) {
    const double lh = rng.Uniform(0.025, 0.09) * height_m;
    double x = 0.06 * width_m;
    while (x < 0.92 * width_m) {
      const int letters = rng.UniformInt(2, 8);
      for (int k = 0; k < letters && x < 0.92 * width_m; ++k) {
        const double gw = lh * rng.Uniform(0.4, 0.9);
        // A glyph: a stem plus one or two bars.
        c.FillRect(x, y, x + 0.25 * gw, y + lh, ink);
        c.FillRect(x, y + lh * rng.Uniform(0.0, 0.8), x + gw,
                   y + lh * rng.Uniform(0.0, 0.8) + 0.2 * lh, ink);
        if (rng.Bernoulli(0.5)) c.FillRect(x + 0.75 * gw, y, x + gw, y + lh, ink);
        x += gw * 1.3;
      }
      x += lh;
    }
    y += lh * rng.Uniform(1.5, 2.5);
  }
  const double border = 0.015;
  const float frame = bg > 0.5f ? 0.15f : 0.9f;
  c.FillRect(0.0, 0.0, width_m, border, frame);
  c.FillRect(0.0, height_m - border, width_m, height_m, frame);
  c.FillRect(0.0, 0.0, border, height_m, frame);
  c.FillRect(width_m - border, 0.0, width_m, height_m, frame);
  c.AddNoise(0.3, 3, 0.08f, Hash(seed, 3));
  c.AddGrain(0.03f, Hash(seed, 4));
  return c;
}

Canvas MakeShopSign(double width_m, double height_m, double texel_m, uint64_t seed) {
  Rng rng(seed);
  Canvas c(width_m, height_m, texel_m);
  const float bg = static_cast<float>(rng.Uniform(0.05, 0.95));
  const float ink = bg > 0.5f ? static_cast<float>(rng.Uniform(0.0, 0.25))
                              : static_cast<float>(rng.Uniform(0.75, 1.0));
  c.FillRect(0.0, 0.0, width_m, height_m, bg);
  const double lh = height_m * rng.Uniform(0.45, 0.65);
  const double y0 = 0.5 * (height_m - lh);
  double x = rng.Uniform(0.05, 0.25) * width_m;
  const double stroke = 0.16 * lh;
  while (x < width_m - 0.6 * lh) {
    const double gw = lh * rng.Uniform(0.5, 0.8);
    // Block letters from a few stroke templates (E, H, L, T, O, U-like).
    const int t = rng.UniformInt(0, 5);
    if (t != 3) c.FillRect(x, y0, x + stroke, y0 + lh, ink);
    if (t == 0 || t == 2 || t == 4 || t == 5) c.FillRect(x, y0, x + gw, y0 + stroke, ink);
    if (t == 0 || t == 3 || t == 4) c.FillRect(x, y0 + lh - stroke, x + gw, y0 + lh, ink);
    if (t == 0 || t == 1)
      c.FillRect(x, y0 + 0.5 * (lh - stroke), x + gw * 0.8, y0 + 0.5 * (lh + stroke), ink);
    if (t == 1 || t == 4 || t == 5) c.FillRect(x + gw - stroke, y0, x + gw, y0 + lh, ink);
    if (t == 3) c.FillRect(x + 0.5 * (gw - stroke), y0, x + 0.5 * (gw + stroke), y0 + lh, ink);
    x += gw + 0.3 * lh;
    if (rng.Bernoulli(0.15)) x += 0.6 * lh;
  }
  c.FillRect(0.0, 0.0, width_m, 0.03, 0.1f);
  c.FillRect(0.0, height_m - 0.03, width_m, height_m, 0.1f);
  c.AddNoise(0.5, 3, 0.06f, Hash(seed, 3));
  c.AddGrain(0.02f, Hash(seed, 4));
  return c;
}

Canvas MakeSurface(SurfaceKind kind, double size_m, double texel_m, uint64_t seed) {
  Canvas c(size_m, size_m, texel_m);
  Rng rng(seed);
  switch (kind) {
    case SurfaceKind::kPlaster: {
      const float base = static_cast<float>(rng.Uniform(0.5, 0.75));
      FillPattern(&c, [&](double, double) { return base; });
      c.AddNoise(2.0, 4, 0.25f, Hash(seed, 1));
      c.AddNoise(0.1, 3, 0.08f, Hash(seed, 2));
      break;
    }
    case SurfaceKind::kRoof:
      FillPattern(&c, [&](double, double) { return 0.45f; });
      c.AddNoise(1.0, 4, 0.2f, Hash(seed, 1));
      c.AddGrain(0.12f, Hash(seed, 2));
      break;
    case SurfaceKind::kCrate: {
      // Planks 12 cm high with dark gaps, grain along them, nails at their ends.
      const float base = static_cast<float>(rng.Uniform(0.4, 0.7));
      FillPattern(&c, [&](double x, double y) {
        const double row = std::floor(y / 0.12);
        if (y - row * 0.12 < 0.012) return 0.12f;
        const float plank = base + 0.2f * (Unit(seed, static_cast<int64_t>(row), 0) - 0.5f);
        const float grain =
            ValueNoise2(static_cast<float>(x / 0.4), static_cast<float>(y / 0.015), seed);
        const double nx = x - 0.5 * std::floor(x / 0.5) - 0.04;
        const double ny = y - row * 0.12 - 0.06;
        if (nx * nx + ny * ny < 0.008 * 0.008) return 0.08f;
        return plank * (0.8f + 0.4f * grain);
      });
      break;
    }
    case SurfaceKind::kMetal: {
      const float base = static_cast<float>(rng.Uniform(0.2, 0.5));
      FillPattern(&c, [&](double x, double y) {
        return base + 0.15f * (ValueNoise2(static_cast<float>(x / 0.01),
                                           static_cast<float>(y / 0.3), seed) -
                               0.5f);
      });
      for (int s = 0; s < 6; ++s) {
        const double x = rng.Uniform(0.0, size_m - 0.2), y = rng.Uniform(0.0, size_m - 0.2);
        c.FillRect(x, y, x + rng.Uniform(0.05, 0.2), y + rng.Uniform(0.05, 0.15),
                   static_cast<float>(rng.Uniform(0.6, 1.0)));
      }
      c.AddNoise(0.3, 3, 0.1f, Hash(seed, 3));
      break;
    }
    case SurfaceKind::kPole: {
      FillPattern(&c, [&](double, double y) {
        const double band = y - 1.0 * std::floor(y / 1.0);
        return band < 0.08 ? 0.75f : 0.22f;
      });
      for (int s = 0; s < 4; ++s) {
        const double x = rng.Uniform(0.0, size_m - 0.1), y = rng.Uniform(0.5, size_m - 0.2);
        c.FillRect(x, y, x + 0.08, y + rng.Uniform(0.05, 0.12),
                   static_cast<float>(rng.Uniform(0.6, 1.0)));
      }
      c.AddNoise(0.5, 3, 0.1f, Hash(seed, 3));
      break;
    }
  }
  c.AddGrain(0.03f, Hash(seed, 9));
  return c;
}

}  // namespace longmap::sim
