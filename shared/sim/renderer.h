#pragma once

// Renders grey images of a World by per-pixel ray casting through a real camera model: every
// pixel's bearing comes from Camera::Unproject, so the distortion of the image is exactly the
// model's (pinhole-radtan, equidistant, FOV). Bearings and pixel footprints are computed once per
// camera; a frame then costs one ray per pixel (shadows come from a per-session SunVisibility
// map), and 4 more rays (rotated-grid supersampling) only on pixels where the surface changes
// between neighbours, the only places where a single filtered sample aliases. Textures are
// filtered by the footprint (texture.h), so a static scene seen from a moving camera does not
// shimmer.
//
// Rendering produces linear radiance; SensorModel (sensor_model.h) turns it into 8-bit pixels.

#include <vector>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/sensors/camera.h"
#include "shared/sim/appearance.h"
#include "shared/sim/sun_visibility.h"
#include "shared/sim/world.h"

namespace longmap::sim {

struct RenderOptions {
  int num_threads = 2;             // rows are shared among this many std::threads
  bool edge_supersampling = true;  // 4 rotated-grid rays on geometry and shadow edges
  bool cast_shadows = true;        // sun shadows: from the SunVisibility given, else shadow rays
  double max_distance_m = 1000.0;  // rays beyond this see the sky

  core::Status Validate() const;
};

// A linear radiance image, row-major, width x height.
struct RadianceImage {
  int width = 0;
  int height = 0;
  std::vector<float> radiance;
};

class Renderer {
 public:
  // `world` must outlive the renderer.
  Renderer(const World* world, RenderOptions options);

  // Precomputes the rays of `camera`; returns its index for Render.
  int AddCamera(const sensors::Camera& camera);
  const RenderOptions& options() const { return options_; }
  const sensors::Camera& camera(int index) const {
    return cameras_[static_cast<size_t>(index)].camera;
  }

  // The image of camera `camera_index` at pose T_W_C under `appearance`. `shadows` holds the
  // precomputed sun visibility of this appearance's sun; without it, shadows are ray traced per
  // pixel (slow: meant for single frames).
  void Render(int camera_index, const core::SE3& T_W_C, const Appearance& appearance,
              const SunVisibility* shadows, RadianceImage* out) const;

  // The radiance a single ray sees, for tests and probes. `footprint_rad` is the pixel's angular
  // size; `id` (optional) receives the surface id used for edge detection.
  float Trace(const float o_W[3], const float d_W[3], float footprint_rad,
              const Appearance& appearance, const SunVisibility* shadows,
              uint32_t* id = nullptr) const;

 private:
  struct CameraRays {
    sensors::Camera camera;
    std::vector<float> centre;     // 3 floats per pixel: unit bearing in C of the pixel centre
    std::vector<float> sub;        // 12 floats per pixel: 4 rotated-grid sub-pixel bearings
    std::vector<float> footprint;  // per pixel: angular pixel size (rad)
    std::vector<uint8_t> valid;    // 0 where the model cannot unproject the pixel
  };
  struct FrameContext;

  void RenderRows(const CameraRays& rays, const FrameContext& ctx, int pass, RadianceImage* out,
                  std::vector<uint32_t>* ids, int row_begin, int row_end) const;

  const World* world_;
  RenderOptions options_;
  std::vector<CameraRays> cameras_;
};

}  // namespace longmap::sim
