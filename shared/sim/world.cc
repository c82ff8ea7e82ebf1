#include "shared/sim/world.h"

#include <algorithm>
#include <cmath>

#include "shared/core/check.h"

namespace longmap::sim {
namespace {

// Slab test (Kay & Kajiya): the ray enters the box at the largest of the per-axis entry t's and
// leaves at the smallest exit t. `inv_d` may hold +-inf for axis-parallel rays. Returns the entry
// t and its face, or false when the ray misses, starts inside, or enters outside (t_min, t_max].
inline bool IntersectBox(const AxisBox& b, const float o[3], const float inv_d[3], float t_min,
                         float t_max, float* t_hit, int* face) {
  // Unrolled: this is the innermost loop of the renderer.
  float tx0 = (b.lo[0] - o[0]) * inv_d[0], tx1 = (b.hi[0] - o[0]) * inv_d[0];
  float ty0 = (b.lo[1] - o[1]) * inv_d[1], ty1 = (b.hi[1] - o[1]) * inv_d[1];
  float tz0 = (b.lo[2] - o[2]) * inv_d[2], tz1 = (b.hi[2] - o[2]) * inv_d[2];
  if (tx0 > tx1) std::swap(tx0, tx1);
  if (ty0 > ty1) std::swap(ty0, ty1);
  if (tz0 > tz1) std::swap(tz0, tz1);
  const float t_far = std::min(tx1, std::min(ty1, tz1));
  float t_near = tx0;
  int near_axis = 0;
  if (ty0 > t_near) {
    t_near = ty0;
    near_axis = 1;
  }
  if (tz0 > t_near) {
    t_near = tz0;
    near_axis = 2;
  }
  if (t_near > t_far || t_near <= t_min || t_near > t_max) return false;
  *t_hit = t_near;
  // Entering through the lo face when moving towards +axis.
  *face = 2 * near_axis + (inv_d[near_axis] > 0.0f ? 0 : 1);
  return true;
}

inline void InverseDirection(const float d[3], float inv_d[3]) {
  for (int a = 0; a < 3; ++a)
    inv_d[a] = d[a] != 0.0f ? 1.0f / d[a] : (std::signbit(d[a]) ? -3.0e38f : 3.0e38f);
}

}  // namespace

int World::AddTexture(MipTexture texture) {
  textures_.push_back(std::move(texture));
  return static_cast<int>(textures_.size()) - 1;
}

int World::AddMaterial(const Material& material) {
  LONGMAP_CHECK(material.texture >= 0 && material.texture < static_cast<int>(textures_.size()),
                "material refers to a missing texture");
  LONGMAP_CHECK(material.variant_texture < static_cast<int>(textures_.size()),
                "material refers to a missing variant texture");
  materials_.push_back(material);
  return static_cast<int>(materials_.size()) - 1;
}

int World::AddBox(const AxisBox& box, const std::array<int, kNumBoxFaces>& materials) {
  LONGMAP_CHECK(!finalized_, "AddBox after Finalize");
  for (int a = 0; a < 3; ++a) LONGMAP_CHECK(box.lo[a] < box.hi[a], "degenerate box");
  for (int m : materials) {
    LONGMAP_CHECK(m >= 0 && m < static_cast<int>(materials_.size()),
                  "box refers to a missing material");
  }
  boxes_.push_back(box);
  box_materials_.push_back(materials);
  return static_cast<int>(boxes_.size()) - 1;
}

void World::SetGround(float ground_z_m, int material) {
  LONGMAP_CHECK(material >= 0 && material < static_cast<int>(materials_.size()),
                "ground refers to a missing material");
  ground_z_ = ground_z_m;
  ground_material_ = material;
}

void World::Finalize(float grid_cell_m) {
  LONGMAP_CHECK(ground_material_ >= 0, "World::Finalize without a ground");
  grid_ = UniformGrid2D(boxes_, grid_cell_m);
  finalized_ = true;
}

size_t World::TextureMemoryBytes() const {
  size_t bytes = 0;
  for (const MipTexture& t : textures_) bytes += t.MemoryBytes();
  return bytes;
}

RayHit World::Intersect(const float o[3], const float d[3], float t_min, float t_max) const {
  RayHit hit;
  hit.t = t_max;
  if (d[2] < 0.0f && o[2] > ground_z_) {
    const float t_ground = (ground_z_ - o[2]) / d[2];
    if (t_ground > t_min && t_ground <= t_max) {
      hit.t = t_ground;
      hit.object = RayHit::kGround;
      hit.face = 5;
    }
  }
  float inv_d[3];
  InverseDirection(d, inv_d);
  // Mailbox of the last boxes tested: a building spans many cells, and a ray grazing its facade
  // would test it again in every one of them.
  uint32_t recent[4] = {~0u, ~0u, ~0u, ~0u};
  int next_slot = 0;
  grid_.Walk(o, d, t_min, hit.t, [&](const uint32_t* items, int count, float, float) {
    for (int k = 0; k < count; ++k) {
      const uint32_t id = items[k];
      if (id == recent[0] || id == recent[1] || id == recent[2] || id == recent[3]) continue;
      recent[next_slot] = id;
      next_slot = (next_slot + 1) & 3;
      float t;
      int face;
      if (IntersectBox(boxes_[id], o, inv_d, t_min, hit.t, &t, &face)) {
        hit.t = t;
        hit.object = static_cast<int>(items[k]);
        hit.face = face;
      }
    }
    return hit.t;
  });
  return hit;
}

bool World::Occluded(const float o[3], const float d[3], float t_min, float t_max) const {
  if (d[2] < 0.0f && o[2] > ground_z_ && (ground_z_ - o[2]) / d[2] <= t_max) return true;
  float inv_d[3];
  InverseDirection(d, inv_d);
  bool occluded = false;
  grid_.Walk(o, d, t_min, t_max, [&](const uint32_t* items, int count, float, float) {
    for (int k = 0; k < count; ++k) {
      float t;
      int face;
      if (IntersectBox(boxes_[items[k]], o, inv_d, t_min, t_max, &t, &face)) {
        occluded = true;
        return -1.0f;  // stops the walk
      }
    }
    return t_max;
  });
  return occluded;
}

}  // namespace longmap::sim
