#pragma once

// Landmark bookkeeping of the window: new landmarks are anchored in a new keyframe (in the
// first camera that sees them there), their inverse distance from the anchor frame's other
// cameras (stereo) or, later, from the window's other frames (motion parallax).

#include "shared/core/status.h"
#include "shared/sensors/rig.h"
#include "shared/vio/triangulation.h"
#include "shared/vio/window_state.h"

namespace longmap::vio {

struct LandmarkOptions {
  TriangulationOptions stereo{/*min_parallax_deg=*/0.15, /*min_distance_m=*/0.1,
                              /*max_distance_m=*/100.0, /*max_ray_error_deg=*/0.5};
  TriangulationOptions motion{/*min_parallax_deg=*/1.0, /*min_distance_m=*/0.1,
                              /*max_distance_m=*/100.0, /*max_ray_error_deg=*/0.5};
  int max_landmarks = 400;  // initialized landmarks in the window; beyond it no new ones (count)

  core::Status Validate() const;
};

// Anchors a landmark for every track of `keyframe` that has none yet, and initializes it by
// stereo when the keyframe's other cameras see it. Returns the number created.
int CreateLandmarks(const sensors::Rig& rig, const LandmarkOptions& options, WindowFrame* keyframe,
                    WindowState* state);

// Tries to initialize every uninitialized landmark from the observations in the window's frames
// after its anchor, at their current pose estimates. Returns the number initialized.
int TriangulatePendingLandmarks(const sensors::Rig& rig, const LandmarkOptions& options,
                                WindowState* state);

}  // namespace longmap::vio
