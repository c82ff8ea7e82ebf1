#include "shared/sim/renderer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "shared/sim/noise.h"
#include "shared/sim/parallel.h"

namespace longmap::sim {
namespace {

// Rotated-grid supersampling offsets (px): no two samples share a row or a column, which resolves
// near-horizontal and near-vertical edges (the common ones in a city) at 4 levels each.
constexpr float kSubOffsets[4][2] = {
    {-0.125f, -0.375f}, {0.375f, -0.125f}, {0.125f, 0.375f}, {-0.375f, 0.125f}};

constexpr uint32_t kShadowBit = 1u << 31;

// The two in-plane world axes (a, b) of a face normal to `axis` (world.h).
constexpr int kFaceAxisA[3] = {1, 0, 0};
constexpr int kFaceAxisB[3] = {2, 2, 1};

}  // namespace

core::Status RenderOptions::Validate() const {
  if (num_threads < 1) {
    return core::InvalidArgument("render num_threads must be >= 1, got " +
                                 std::to_string(num_threads));
  }
  if (!(max_distance_m > 0.0)) {
    return core::InvalidArgument("render max_distance_m must be > 0");
  }
  return core::Status::Ok();
}

struct Renderer::FrameContext {
  float R[9];  // R_W_C, row-major
  float o[3];  // camera centre in W
  const Appearance* appearance;
  const SunVisibility* shadows;
};

Renderer::Renderer(const World* world, RenderOptions options) : world_(world), options_(options) {
  LONGMAP_CHECK(world_ != nullptr, "Renderer needs a world");
  LONGMAP_CHECK(options_.Validate().ok(), options_.Validate().ToString());
}

int Renderer::AddCamera(const sensors::Camera& camera) {
  CameraRays rays{camera, {}, {}, {}, {}};
  const int w = camera.width();
  const int h = camera.height();
  const size_t n = static_cast<size_t>(w) * h;
  rays.centre.assign(3 * n, 0.0f);
  rays.sub.assign(12 * n, 0.0f);
  rays.footprint.assign(n, 0.0f);
  rays.valid.assign(n, 0);
  ParallelFor(h, options_.num_threads, 8, [&](int row_begin, int row_end) {
    for (int y = row_begin; y < row_end; ++y) {
      for (int x = 0; x < w; ++x) {
        const size_t p = static_cast<size_t>(y) * w + x;
        Eigen::Vector3d b;
        if (!camera.Unproject(Eigen::Vector2d(x, y), &b)) continue;
        rays.valid[p] = 1;
        for (int k = 0; k < 3; ++k) rays.centre[3 * p + k] = static_cast<float>(b[k]);
        for (int s = 0; s < 4; ++s) {
          Eigen::Vector3d bs;
          if (!camera.Unproject(Eigen::Vector2d(x + kSubOffsets[s][0], y + kSubOffsets[s][1]),
                                &bs)) {
            bs = b;
          }
          for (int k = 0; k < 3; ++k) rays.sub[12 * p + 3 * s + k] = static_cast<float>(bs[k]);
        }
        // Angular size of the pixel: the bearing's change over one pixel in u and in v.
        Eigen::Vector3d bu, bv;
        const bool ok_u = camera.Unproject(Eigen::Vector2d(x + 0.5, y), &bu);
        const bool ok_v = camera.Unproject(Eigen::Vector2d(x, y + 0.5), &bv);
        const double du = ok_u ? 2.0 * (bu - b).norm() : 1.0 / camera.fx();
        const double dv = ok_v ? 2.0 * (bv - b).norm() : 1.0 / camera.fy();
        rays.footprint[p] = static_cast<float>(std::sqrt(du * dv));
      }
    }
  });
  cameras_.push_back(std::move(rays));
  return static_cast<int>(cameras_.size()) - 1;
}

float Renderer::Trace(const float o[3], const float d[3], float footprint_rad,
                      const Appearance& appearance, const SunVisibility* shadows,
                      uint32_t* id) const {
  const World& world = *world_;
  const RayHit hit = world.Intersect(o, d, 0.0f, static_cast<float>(options_.max_distance_m));
  if (hit.object == RayHit::kSky) {
    if (id != nullptr) *id = 0;
    // Brighter towards the horizon (haze), with soft clouds: large, smooth, nearly featureless.
    const float elevation = std::max(0.0f, d[2]);
    const float clouds = ValueNoise3(3.0f * d[0], 3.0f * d[1], 6.0f * d[2], 0xC10D5u);
    return static_cast<float>(appearance.sky_radiance * appearance.gain) *
           (1.0f - 0.25f * elevation) * (0.85f + 0.3f * clouds);
  }
  const int axis = hit.face / 2;
  float n[3];
  FaceNormal(hit.face, n);
  const float p[3] = {o[0] + hit.t * d[0], o[1] + hit.t * d[1], o[2] + hit.t * d[2]};
  const int material_index = hit.object == RayHit::kGround
                                 ? world.ground_material()
                                 : world.box_material(hit.object, hit.face);
  const Material& m = world.materials()[static_cast<size_t>(material_index)];
  const int texture_index =
      (m.variant_texture >= 0 && appearance.change > m.change_key) ? m.variant_texture : m.texture;
  const MipTexture& texture = world.textures()[static_cast<size_t>(texture_index)];

  const int ia = kFaceAxisA[axis];
  const int ib = kFaceAxisB[axis];
  const float u = (p[ia] - m.u0_m) * m.texels_per_m_u;
  const float v = (p[ib] - m.v0_m) * m.texels_per_m_v;
  // Footprint of the pixel on the surface: t * angle across, stretched by 1 / cos(incidence)
  // along the ray's projection on the surface.
  const float cos_incidence = std::max(std::abs(d[axis]), 1e-3f);
  const float texels_per_m = std::max(std::abs(m.texels_per_m_u), std::abs(m.texels_per_m_v));
  const float width_texels = hit.t * footprint_rad * texels_per_m;
  float major_u = d[ia] * m.texels_per_m_u;
  float major_v = d[ib] * m.texels_per_m_v;
  const float major_norm = std::sqrt(major_u * major_u + major_v * major_v);
  float anisotropy = 1.0f;
  if (major_norm > 1e-6f) {
    major_u /= major_norm;
    major_v /= major_norm;
    anisotropy = std::min(1.0f / cos_incidence, 16.0f);
  }
  const float albedo = texture.Sample(u, v, width_texels, major_u, major_v, anisotropy);

  // Lambert: ambient sky light (a vertical face sees half the sky, a bottom face little of it)
  // plus the sun where it is not shadowed.
  const float ambient_view = axis == 2 ? (n[2] > 0.0f ? 1.0f : 0.3f) : 0.7f;
  float irradiance = static_cast<float>(appearance.ambient_irradiance) * ambient_view;
  const float s[3] = {static_cast<float>(appearance.sun_direction_W.x()),
                      static_cast<float>(appearance.sun_direction_W.y()),
                      static_cast<float>(appearance.sun_direction_W.z())};
  const float n_dot_s = n[axis] * s[axis];
  float visibility = 0.0f;
  if (n_dot_s > 0.0f) {
    visibility = 1.0f;
    if (options_.cast_shadows) {
      if (shadows != nullptr) {
        visibility = shadows->At(hit.object, hit.face, p[ia], p[ib]);
      } else {
        const float q[3] = {p[0] + 2e-3f * n[0], p[1] + 2e-3f * n[1], p[2] + 2e-3f * n[2]};
        visibility = world.Occluded(q, s, 0.0f, 500.0f) ? 0.0f : 1.0f;
      }
    }
    irradiance += static_cast<float>(appearance.sun_irradiance) * n_dot_s * visibility;
  }
  // Ray-traced shadows have hard edges that alias like geometry edges; the visibility map's are
  // already filtered (bilinear over 5 cm), so they need no supersampling.
  const bool hard_shadow = shadows == nullptr && n_dot_s > 0.0f && visibility < 0.5f;
  if (id != nullptr) {
    *id = (static_cast<uint32_t>(hit.object + 2) << 3 | static_cast<uint32_t>(hit.face)) |
          (hard_shadow ? kShadowBit : 0u);
  }
  return albedo * irradiance * static_cast<float>(appearance.gain);
}

void Renderer::RenderRows(const CameraRays& rays, const FrameContext& ctx, int pass,
                          RadianceImage* out, std::vector<uint32_t>* ids, int row_begin,
                          int row_end) const {
  const int w = rays.camera.width();
  const int h = rays.camera.height();
  const float* R = ctx.R;
  for (int y = row_begin; y < row_end; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t p = static_cast<size_t>(y) * w + x;
      if (!rays.valid[p]) {
        if (pass == 0) {
          out->radiance[p] = 0.0f;
          (*ids)[p] = 1u;
        }
        continue;
      }
      if (pass == 0) {
        const float* b = &rays.centre[3 * p];
        const float d[3] = {R[0] * b[0] + R[1] * b[1] + R[2] * b[2],
                            R[3] * b[0] + R[4] * b[1] + R[5] * b[2],
                            R[6] * b[0] + R[7] * b[1] + R[8] * b[2]};
        out->radiance[p] =
            Trace(ctx.o, d, rays.footprint[p], *ctx.appearance, ctx.shadows, &(*ids)[p]);
        continue;
      }
      // Pass 1: supersample where a 4-neighbour shows another surface or shadow.
      const uint32_t id = (*ids)[p];
      const bool edge = (x > 0 && (*ids)[p - 1] != id) || (x + 1 < w && (*ids)[p + 1] != id) ||
                        (y > 0 && (*ids)[p - w] != id) || (y + 1 < h && (*ids)[p + w] != id);
      if (!edge) continue;
      float sum = 0.0f;
      for (int s = 0; s < 4; ++s) {
        const float* b = &rays.sub[12 * p + 3 * s];
        const float d[3] = {R[0] * b[0] + R[1] * b[1] + R[2] * b[2],
                            R[3] * b[0] + R[4] * b[1] + R[5] * b[2],
                            R[6] * b[0] + R[7] * b[1] + R[8] * b[2]};
        sum += Trace(ctx.o, d, 0.5f * rays.footprint[p], *ctx.appearance, ctx.shadows);
      }
      out->radiance[p] = 0.25f * sum;
    }
  }
}

void Renderer::Render(int camera_index, const core::SE3& T_W_C, const Appearance& appearance,
                      const SunVisibility* shadows, RadianceImage* out) const {
  LONGMAP_CHECK(camera_index >= 0 && camera_index < static_cast<int>(cameras_.size()),
                "unknown camera index");
  const CameraRays& rays = cameras_[static_cast<size_t>(camera_index)];
  FrameContext ctx;
  const Eigen::Matrix3d R = T_W_C.R();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) ctx.R[3 * r + c] = static_cast<float>(R(r, c));
    ctx.o[r] = static_cast<float>(T_W_C.t()[r]);
  }
  ctx.appearance = &appearance;
  ctx.shadows = shadows;
  out->width = rays.camera.width();
  out->height = rays.camera.height();
  out->radiance.resize(static_cast<size_t>(out->width) * out->height);
  std::vector<uint32_t> ids(out->radiance.size());
  const int passes = options_.edge_supersampling ? 2 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    ParallelFor(out->height, options_.num_threads, 4,
                [&](int begin, int end) { RenderRows(rays, ctx, pass, out, &ids, begin, end); });
  }
}

}  // namespace longmap::sim
