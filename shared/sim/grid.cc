#include "shared/sim/grid.h"

#include <algorithm>
#include <cmath>

namespace longmap::sim {

UniformGrid2D::UniformGrid2D(const std::vector<AxisBox>& boxes, float cell_size_m) {
  LONGMAP_CHECK(cell_size_m > 0.0f, "grid cell size must be positive");
  if (boxes.empty()) return;
  float min_x = boxes[0].lo[0], min_y = boxes[0].lo[1];
  float max_x = boxes[0].hi[0], max_y = boxes[0].hi[1];
  for (const AxisBox& b : boxes) {
    min_x = std::min(min_x, b.lo[0]);
    min_y = std::min(min_y, b.lo[1]);
    max_x = std::max(max_x, b.hi[0]);
    max_y = std::max(max_y, b.hi[1]);
  }
  cell_ = cell_size_m;
  inv_cell_ = 1.0f / cell_size_m;
  // One cell of margin so that box faces on the outer boundary are strictly inside.
  x0_ = min_x - cell_;
  y0_ = min_y - cell_;
  nx_ = static_cast<int>(std::ceil((max_x - x0_) * inv_cell_)) + 1;
  ny_ = static_cast<int>(std::ceil((max_y - y0_) * inv_cell_)) + 1;
  const size_t cells = static_cast<size_t>(nx_) * ny_;
  std::vector<std::vector<uint32_t>> lists(cells);
  cell_top_z_.assign(cells, -3.0e38f);
  for (size_t i = 0; i < boxes.size(); ++i) {
    const AxisBox& b = boxes[i];
    // A box touching a cell boundary belongs to both cells (closed intervals), so a ray that
    // grazes the boundary still finds it.
    const int ix0 = std::max(0, static_cast<int>(std::floor((b.lo[0] - x0_) * inv_cell_ - 1e-4f)));
    const int iy0 = std::max(0, static_cast<int>(std::floor((b.lo[1] - y0_) * inv_cell_ - 1e-4f)));
    const int ix1 =
        std::min(nx_ - 1, static_cast<int>(std::floor((b.hi[0] - x0_) * inv_cell_ + 1e-4f)));
    const int iy1 =
        std::min(ny_ - 1, static_cast<int>(std::floor((b.hi[1] - y0_) * inv_cell_ + 1e-4f)));
    for (int iy = iy0; iy <= iy1; ++iy) {
      for (int ix = ix0; ix <= ix1; ++ix) {
        const size_t c = static_cast<size_t>(iy) * nx_ + ix;
        lists[c].push_back(static_cast<uint32_t>(i));
        cell_top_z_[c] = std::max(cell_top_z_[c], b.hi[2]);
      }
    }
  }
  cell_start_.resize(cells + 1);
  cell_start_[0] = 0;
  for (size_t c = 0; c < cells; ++c) {
    cell_start_[c + 1] = cell_start_[c] + static_cast<uint32_t>(lists[c].size());
    items_.insert(items_.end(), lists[c].begin(), lists[c].end());
  }
}

}  // namespace longmap::sim
