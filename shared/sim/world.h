#pragma once

// The simulated world W: axis-aligned boxes (buildings, posters, clutter) standing on a ground
// plane z = ground_z, every face textured. W is z-up, gravity along -z. Geometry and textures
// are fixed per city; what changes between sessions (sun, exposure, swapped posters) is the
// Appearance the renderer is given.

#include <array>
#include <cstdint>
#include <vector>

#include "shared/sim/grid.h"
#include "shared/sim/texture.h"

namespace longmap::sim {

// Box faces: 0 = -x, 1 = +x, 2 = -y, 3 = +y, 4 = -z (bottom), 5 = +z (top).
constexpr int kNumBoxFaces = 6;

// How a face's world coordinates map to its texture. A face normal to axis n is parametrized by
// the two other axes (a, b) = (y, z) for x faces, (x, z) for y faces, (x, y) for z faces and the
// ground: u = (a - u0_m) * texels_per_m_u, v = (b - v0_m) * texels_per_m_v (level-0 texels).
struct Material {
  int texture = 0;
  // The texture this face shows once the appearance change exceeds change_key (posters and shop
  // signs that are replaced "months later"); -1 when the face never changes.
  int variant_texture = -1;
  float change_key = 1.0f;  // in [0, 1): the change level from which the variant shows
  float u0_m = 0.0f;
  float v0_m = 0.0f;
  float texels_per_m_u = 50.0f;
  float texels_per_m_v = 50.0f;
};

struct RayHit {
  static constexpr int kSky = -2;
  static constexpr int kGround = -1;
  float t = 0.0f;     // distance along the (unit) ray, m
  int object = kSky;  // box index, kGround, or kSky
  int face = 5;       // box face (ground: 5, facing up)
};

class World {
 public:
  int AddTexture(MipTexture texture);
  int AddMaterial(const Material& material);
  // Returns the box index.
  int AddBox(const AxisBox& box, const std::array<int, kNumBoxFaces>& materials);
  void SetGround(float ground_z_m, int material);
  // Builds the acceleration grid; call once after the last AddBox.
  void Finalize(float grid_cell_m = 2.0f);

  // Nearest hit of the ray o + t d (d unit) with t in (t_min, t_max].
  RayHit Intersect(const float o[3], const float d[3], float t_min, float t_max) const;
  // Whether anything blocks the ray in (t_min, t_max]: the shadow test.
  bool Occluded(const float o[3], const float d[3], float t_min, float t_max) const;

  const std::vector<AxisBox>& boxes() const { return boxes_; }
  const std::vector<MipTexture>& textures() const { return textures_; }
  const std::vector<Material>& materials() const { return materials_; }
  int box_material(int box, int face) const {
    return box_materials_[static_cast<size_t>(box)][static_cast<size_t>(face)];
  }
  float ground_z() const { return ground_z_; }
  int ground_material() const { return ground_material_; }
  size_t TextureMemoryBytes() const;

 private:
  std::vector<AxisBox> boxes_;
  std::vector<std::array<int, kNumBoxFaces>> box_materials_;
  std::vector<MipTexture> textures_;
  std::vector<Material> materials_;
  float ground_z_ = 0.0f;
  int ground_material_ = -1;
  UniformGrid2D grid_;
  bool finalized_ = false;
};

// The outward normal of a box face.
inline void FaceNormal(int face, float n[3]) {
  n[0] = n[1] = n[2] = 0.0f;
  n[face / 2] = (face % 2 == 0) ? -1.0f : 1.0f;
}

}  // namespace longmap::sim
