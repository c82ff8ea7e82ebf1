#pragma once

// A uniform 2D grid over the xy extent of axis-aligned boxes: the acceleration structure of the
// simulator's ray caster. Cities are 2.5D (boxes standing on a ground plane), so a grid over xy
// walked with a 2D DDA (Amanatides & Woo 1987) visits only the few cells a ray crosses, and each
// cell's maximum height lets a ray skip cells it passes above (the sky, rooftops).

#include <algorithm>
#include <cstdint>
#include <vector>

#include "shared/core/check.h"

namespace longmap::sim {

struct AxisBox {
  float lo[3];
  float hi[3];
};

class UniformGrid2D {
 public:
  UniformGrid2D() = default;
  // Cells of `cell_size_m` covering every box; each cell lists the boxes overlapping it.
  UniformGrid2D(const std::vector<AxisBox>& boxes, float cell_size_m);

  bool empty() const { return nx_ == 0; }
  int nx() const { return nx_; }
  int ny() const { return ny_; }

  // Visits the cells the ray o + t d, t in [t_min, t_max], crosses, in order. For each cell,
  // `visit(const uint32_t* items, int count, float t_enter, float t_exit)` is called (only when
  // the ray is below the cell's tallest box somewhere inside it) and returns the t of the nearest
  // hit so far (or t_max): the walk stops once a hit lies before the current cell's exit.
  template <typename Visit>
  void Walk(const float o[3], const float d[3], float t_min, float t_max, Visit&& visit) const;

 private:
  float x0_ = 0.0f;
  float y0_ = 0.0f;
  float cell_ = 1.0f;
  float inv_cell_ = 1.0f;
  int nx_ = 0;
  int ny_ = 0;
  std::vector<uint32_t> cell_start_;  // nx*ny+1 offsets into items_
  std::vector<uint32_t> items_;
  std::vector<float> cell_top_z_;  // tallest box top per cell
};

template <typename Visit>
void UniformGrid2D::Walk(const float o[3], const float d[3], float t_min, float t_max,
                         Visit&& visit) const {
  if (nx_ == 0) return;
  // Clip the ray to the grid's xy rectangle.
  const float x1 = x0_ + cell_ * static_cast<float>(nx_);
  const float y1 = y0_ + cell_ * static_cast<float>(ny_);
  float t0 = t_min;
  float t1 = t_max;
  const float lo[2] = {x0_, y0_};
  const float hi[2] = {x1, y1};
  for (int a = 0; a < 2; ++a) {
    if (d[a] == 0.0f) {
      if (o[a] < lo[a] || o[a] >= hi[a]) return;
      continue;
    }
    const float inv = 1.0f / d[a];
    float ta = (lo[a] - o[a]) * inv;
    float tb = (hi[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return;

  const float px = o[0] + d[0] * t0;
  const float py = o[1] + d[1] * t0;
  int ix = std::clamp(static_cast<int>((px - x0_) * inv_cell_), 0, nx_ - 1);
  int iy = std::clamp(static_cast<int>((py - y0_) * inv_cell_), 0, ny_ - 1);
  const int step_x = d[0] > 0.0f ? 1 : -1;
  const int step_y = d[1] > 0.0f ? 1 : -1;
  constexpr float kInf = 3.0e38f;
  // t at which the ray crosses the next cell boundary in x and y, and the t per cell.
  float t_next_x = kInf;
  float t_next_y = kInf;
  float dt_x = kInf;
  float dt_y = kInf;
  if (d[0] != 0.0f) {
    const float bx = x0_ + cell_ * static_cast<float>(ix + (step_x > 0 ? 1 : 0));
    t_next_x = (bx - o[0]) / d[0];
    dt_x = cell_ / std::abs(d[0]);
  }
  if (d[1] != 0.0f) {
    const float by = y0_ + cell_ * static_cast<float>(iy + (step_y > 0 ? 1 : 0));
    t_next_y = (by - o[1]) / d[1];
    dt_y = cell_ / std::abs(d[1]);
  }

  float t_enter = t0;
  while (true) {
    const float t_exit = std::min(std::min(t_next_x, t_next_y), t1);
    const int cell = iy * nx_ + ix;
    // The ray's lowest z inside the cell is at one of its ends (z is linear in t).
    const float z_enter = o[2] + d[2] * t_enter;
    const float z_exit = o[2] + d[2] * t_exit;
    const uint32_t begin = cell_start_[static_cast<size_t>(cell)];
    const uint32_t end = cell_start_[static_cast<size_t>(cell) + 1];
    if (begin != end && std::min(z_enter, z_exit) <= cell_top_z_[static_cast<size_t>(cell)]) {
      const float t_hit =
          visit(items_.data() + begin, static_cast<int>(end - begin), t_enter, t_exit);
      if (t_hit <= t_exit) return;
      t1 = std::min(t1, t_hit);
    }
    if (t_exit >= t1) return;
    t_enter = t_exit;
    if (t_next_x < t_next_y) {
      ix += step_x;
      if (ix < 0 || ix >= nx_) return;
      t_next_x += dt_x;
    } else {
      iy += step_y;
      if (iy < 0 || iy >= ny_) return;
      t_next_y += dt_y;
    }
  }
}

}  // namespace longmap::sim
