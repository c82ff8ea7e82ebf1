// Noise, textures and the acceleration grid: deterministic values, mip-map averages, filtering
// by footprint, and grid traversal that finds the same hit as brute force.

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Core>

#include "shared/sim/noise.h"
#include "shared/sim/texture.h"
#include "shared/sim/texture_generator.h"
#include "shared/sim/world.h"

namespace longmap::sim {
namespace {

TEST(NoiseTest, ValueNoiseIsDeterministicBoundedAndHitsLatticeValues) {
  EXPECT_EQ(ValueNoise2(3.25f, -7.5f, 9), ValueNoise2(3.25f, -7.5f, 9));
  EXPECT_NE(ValueNoise2(3.25f, -7.5f, 9), ValueNoise2(3.25f, -7.5f, 10));
  for (float x = -5.0f; x < 5.0f; x += 0.37f) {
    const float v = FractalNoise2(x, 0.5f * x, 4, 0.5f, 3);
    EXPECT_GE(v, 0.0f);
    EXPECT_LE(v, 1.0f);
  }
  // Quintic interpolation: at lattice points the noise is the lattice value, whose
  // neighbourhood is flat to first order (continuous derivative).
  const float a = ValueNoise2(2.0f, 3.0f, 1);
  EXPECT_NEAR(ValueNoise2(2.0f + 1e-3f, 3.0f, 1), a, 1e-5f);
  EXPECT_NEAR(FastLog2(10.0f), std::log2(10.0f), 5e-3f);
  EXPECT_EQ(FastFloor(-0.5f), -1.0f);
  EXPECT_EQ(FastFloor(2.0f), 2.0f);
}

TEST(MipTextureTest, LevelsAreBoxFilteredAndSamplingFollowsTheFootprint) {
  // A checkerboard of 1-texel squares: level 0 alternates 0 / 255, level 1 is uniform grey.
  std::vector<uint8_t> texels(16 * 16);
  for (int j = 0; j < 16; ++j) {
    for (int i = 0; i < 16; ++i) texels[static_cast<size_t>(j * 16 + i)] = ((i + j) % 2) ? 255 : 0;
  }
  const MipTexture t(16, 16, texels);
  ASSERT_EQ(t.levels(), 5);
  EXPECT_NEAR(t.SampleLevel(1, 5.0f, 7.0f), 128.0f / 255.0f, 1e-6f);
  // A texel centre at full resolution returns that texel.
  EXPECT_NEAR(t.Sample(3.5f, 2.5f, 1.0f), 1.0f, 1e-6f);
  // A footprint of 2 texels averages the checker: no aliasing, whatever the sub-texel offset.
  for (float du = 0.0f; du < 1.0f; du += 0.1f) {
    EXPECT_NEAR(t.Sample(3.5f + du, 2.5f, 2.0f), 128.0f / 255.0f, 1e-6f);
  }
  // Wraps around (repeat).
  EXPECT_NEAR(t.Sample(3.5f + 16.0f, 2.5f - 32.0f, 1.0f), 1.0f, 1e-6f);
  // Anisotropic taps along the checker's diagonal-free axis average too.
  EXPECT_NEAR(t.Sample(3.5f, 2.5f, 1.0f, 1.0f, 0.0f, 2.0f), 0.5f, 0.02f);
}

TEST(TextureGeneratorTest, FacadesAreDeterministicPerSeedAndRichInContrast) {
  FacadeSpec spec;
  spec.width_m = 8.0;
  spec.height_m = 10.0;
  const Canvas a = MakeFacade(spec, 4), b = MakeFacade(spec, 4), c = MakeFacade(spec, 5);
  EXPECT_EQ(a.width(), 512);  // 8 m / 2 cm = 400 -> 512
  EXPECT_EQ(a.height(), 512);
  const MipTexture ta = a.ToTexture(), tb = b.ToTexture(), tc = c.ToTexture();
  EXPECT_EQ(ta.Level0(), tb.Level0());
  EXPECT_NE(ta.Level0(), tc.Level0());
  // Contrast at several scales: dark and bright texels both present.
  int dark = 0, bright = 0;
  for (const uint8_t v : ta.Level0()) {
    dark += v < 60;
    bright += v > 170;
  }
  EXPECT_GT(dark, 1000);
  EXPECT_GT(bright, 1000);
}

TEST(WorldTest, GridTraversalFindsTheNearestBoxLikeBruteForce) {
  World world;
  Material m;
  m.texture = world.AddTexture(MipTexture(1, 1, {128}));
  const int mat = world.AddMaterial(m);
  std::array<int, kNumBoxFaces> faces;
  faces.fill(mat);
  Rng rng(3);
  std::vector<AxisBox> boxes;
  for (int k = 0; k < 60; ++k) {
    const float x = static_cast<float>(rng.Uniform(-20, 20)),
                y = static_cast<float>(rng.Uniform(-20, 20));
    const float w = static_cast<float>(rng.Uniform(0.2, 4)),
                d = static_cast<float>(rng.Uniform(0.2, 4));
    const AxisBox b{{x, y, 0.0f}, {x + w, y + d, static_cast<float>(rng.Uniform(0.5, 10))}};
    boxes.push_back(b);
    world.AddBox(b, faces);
  }
  world.SetGround(0.0f, mat);
  world.Finalize(2.0f);
  for (int k = 0; k < 2000; ++k) {
    const float o[3] = {static_cast<float>(rng.Uniform(-25, 25)),
                        static_cast<float>(rng.Uniform(-25, 25)),
                        static_cast<float>(rng.Uniform(0.1, 12))};
    Eigen::Vector3f dir(static_cast<float>(rng.Gaussian()), static_cast<float>(rng.Gaussian()),
                        static_cast<float>(rng.Gaussian()));
    dir.normalize();
    const float d[3] = {dir.x(), dir.y(), dir.z()};
    // Brute force over all boxes and the ground, from outside the boxes only.
    bool inside = false;
    float best = 1000.0f;
    int best_object = RayHit::kSky;
    if (d[2] < 0.0f && -o[2] / d[2] <= 1000.0f) {
      best = -o[2] / d[2];
      best_object = RayHit::kGround;
    }
    for (size_t b = 0; b < boxes.size(); ++b) {
      float t0 = -1e30f, t1 = 1e30f;
      bool in = true;
      for (int a = 0; a < 3; ++a) {
        in = in && o[a] > boxes[b].lo[a] && o[a] < boxes[b].hi[a];
        float ta = (boxes[b].lo[a] - o[a]) / d[a], tb = (boxes[b].hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      inside = inside || in;
      if (t0 <= t1 && t0 > 0.0f && t0 < best) {
        best = t0;
        best_object = static_cast<int>(b);
      }
    }
    if (inside) continue;
    const RayHit hit = world.Intersect(o, d, 0.0f, 1000.0f);
    ASSERT_EQ(hit.object, best_object) << "ray " << k;
    if (best_object != RayHit::kSky) {
      EXPECT_NEAR(hit.t, best, 1e-4f * std::max(1.0f, best));
    }
  }
}

}  // namespace
}  // namespace longmap::sim
