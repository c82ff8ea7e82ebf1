#pragma once

// Keyframe selection (OKVIS / VINS): the newest frame becomes a keyframe when it has moved the
// image enough since the last keyframe (parallax after compensating the rotation, so a pure
// rotation does not count), when the tracks shared with the last keyframe thin out, or when too
// much time has passed (the IMU term's covariance grows with its length and the bias random
// walk must be sampled).

#include <unordered_map>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/sensors/camera.h"
#include "shared/vio/window_state.h"

namespace longmap::vio {

struct KeyframeOptions {
  double min_parallax_px = 12.0;   // mean rotation-compensated parallax to the last keyframe
  double min_shared_ratio = 0.75;  // fraction of the keyframe's tracks still seen
  double max_interval_s = 0.5;     // longest time between keyframes (s)
  double min_interval_s = 0.0;     // shortest (s); 0 allows every frame

  core::Status Validate() const;
};

struct KeyframeDecision {
  bool is_keyframe = false;
  double mean_parallax_px = 0.0;
  double shared_ratio = 1.0;
};

// Camera 0 of `keyframe` against camera 0 of `frame`, with both frames' current pose estimates
// for the rotation compensation (R_C_Ckf from T_I_C0).
KeyframeDecision SelectKeyframe(const KeyframeOptions& options, const sensors::Camera& camera,
                                const core::SE3& T_I_C, const WindowFrame& keyframe,
                                const WindowFrame& frame);

}  // namespace longmap::vio
