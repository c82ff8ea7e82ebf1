#pragma once

// Vision-only structure from motion over the first frames, the input of the visual-inertial
// alignment (initialization.h) for a moving start. The rotations come from the gyro (accurate to
// a fraction of a degree over a second even with the bias unknown), so only positions are
// searched for, which is linear:
//   stereo: points from the stereo pairs; each frame's position from the points it sees,
//           b x (R_C_I (R_V_I^T (X - p) - t_I_C)) = 0, linear in p (3-D-2-D with known
//           rotation); new stereo points added frame by frame; metric scale.
//   mono:   the translation direction between the first and the last frame from the epipolar
//           constraint with known rotation, t . ((R f0) x f1) = 0 (the eigenvector of least
//           eigenvalue), scaled to 1; points triangulated between the two; the frames in between
//           by 3-D-2-D. Needs enough parallax.
// Then a bundle adjustment over all frames (the window's reprojection terms, the first pose held
// by a strong prior) refines rotations and positions. V is camera 0 of the first frame. Mono
// reconstructs the camera itself (the metric lever arm t_I_C would be inconsistent with its
// arbitrary scale and bend the reconstruction by (s - 1) |t_I_C|).

#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "shared/core/se3.h"
#include "shared/sensors/rig.h"
#include "shared/vio/window_landmarks.h"
#include "shared/vio/window_optimizer.h"
#include "shared/vio/window_state.h"

namespace longmap::vio {

struct BootstrapOptions {
  double min_parallax_px = 20.0;        // mono: median rotation-compensated parallax between the
                                        // first and the last frame (px)
  int min_points = 20;                  // points seen by each frame's position solve (count)
  int max_iterations = 10;              // bundle adjustment iterations
  double max_rms_whitened_error = 2.0;  // RMS of the whitened reprojection errors after the
                                        // bundle adjustment (sigmas)
  LandmarkOptions landmarks;
};

struct BootstrapResult {
  bool ok = false;
  std::vector<core::SE3> T_V_C;  // camera 0 poses in V (first one at identity); mono: unit scale
  int num_points = 0;
  double rms_whitened_error = 0.0;  // sigmas
};

// observations[k][c]: track -> observation of frame k in camera c; q_V_I[k]: the gyro's body
// rotations (q_V_I[0] = identity).
BootstrapResult BootstrapVisual(
    const sensors::Rig& rig,
    const std::vector<std::vector<std::unordered_map<uint64_t, Observation>>>& observations,
    const std::vector<Eigen::Quaterniond>& q_V_I, const BootstrapOptions& options);

}  // namespace longmap::vio
