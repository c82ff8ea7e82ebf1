#pragma once

// Precomputed cast shadows: for one sun direction, the fraction of sun each surface point sees,
// sampled on a grid of `texel_m` over every box face that faces the sun and over the ground. The
// sun is fixed within a session, so a session's shadows cost one shadow ray per 5 cm x 5 cm of
// surface once, instead of one per pixel per frame; bilinear lookup gives shadow edges a
// penumbra of about a texel (the sun's 0.5 degree disc behind a building 10 m away gives ~9 cm).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "shared/sim/world.h"

namespace longmap::sim {

class SunVisibility {
 public:
  SunVisibility() = default;
  // `sun_W`: unit vector towards the sun.
  static SunVisibility Compute(const World& world, const Eigen::Vector3d& sun_W, double texel_m,
                               int num_threads);

  // Sun visibility in [0, 1] at the point with in-face coordinates (a, b) (world.h) of face
  // `face` of box `object` (or RayHit::kGround). Faces turned away from the sun see none.
  float At(int object, int face, float a, float b) const;

  size_t num_samples() const { return samples_.size(); }

 private:
  struct Map {
    int width = 0;
    int height = 0;
    float a0 = 0.0f;  // in-face coordinate of texel (0, 0)'s corner
    float b0 = 0.0f;
    float inv_texel = 1.0f;
    size_t offset = 0;
  };
  float Lookup(const Map& map, float a, float b) const;

  std::vector<int> face_map_;  // per box * 6 + face: index into maps_, or -1 (no sun)
  std::vector<Map> maps_;
  Map ground_;
  bool has_ground_ = false;
  std::vector<uint8_t> samples_;
};

}  // namespace longmap::sim
