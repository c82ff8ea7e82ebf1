#pragma once

// The estimator's start (OpenVINS' InertialInitializer): buffers the frames the estimator hands
// it while it has no state, and fills the window once it can start from them, two ways
// (initialization.h has the math):
//   static:  the IMU says the rig is still over static_start.window_s, and the tracks agree (a
//            constant velocity looks still to the IMU; OpenVINS' disparity check): one keyframe,
//            roll and pitch from gravity, the gyro bias from the mean rate;
//   dynamic: once the buffer spans the dynamic window, every attempt_stride frames: vision alone
//            over `frames` of it (visual_bootstrap.h), aligned to the preintegrated IMU, then a
//            few window optimizations of the joint problem (mono's scale needs them).
// Either way the window gets a prior that fixes the gauge and the starting uncertainty
// (InitialPriorOptions), and landmarks for the new keyframes.
//
// The mission frame M is gravity aligned; the first start puts the body at the origin with yaw 0.
// A re-start continues from the last good position and yaw, carried over the gap on the IMU when
// the gap is at most max_dead_reckoning_s, so the trajectory stays in one mission frame.

#include <deque>
#include <memory>
#include <optional>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/sensors/rig.h"
#include "shared/vio/imu_buffer.h"
#include "shared/vio/initialization.h"
#include "shared/vio/marginalization.h"
#include "shared/vio/visual_bootstrap.h"
#include "shared/vio/window_landmarks.h"
#include "shared/vio/window_optimizer.h"
#include "shared/vio/window_state.h"

namespace longmap::vio {

struct StaticStartOptions {
  double window_s = 0.5;             // IMU span that must look still (s)
  double max_image_motion_px = 2.0;  // median image motion of the tracks over that span (px;
                                     // two observations' noise alone moves ~1.4 sigma)
  int min_features = 8;   // tracks seen at both ends of the span, else the image cannot confirm
                          // stillness (a blackout at constant velocity) (count)
  StaticInitOptions imu;  // the IMU's stillness test (initialization.h)

  core::Status Validate() const;
};

struct DynamicStartOptions {
  double window_s = 1.0;  // frames spanned by a stereo start (s)
  // Mono needs more: its scale is seen only through accelerations, which a short, smooth start
  // barely has (at constant velocity s and v trade off exactly), and the alignment ignores the
  // accel bias, whose error relative to the excitation becomes the scale's.
  double mono_window_s = 2.0;             // (s)
  double min_mono_accel_std_mps2 = 0.25;  // excitation a mono start needs: RMS spread of the
                                          // accel vectors over its window (m/s^2, VINS-Mono's)
  int frames = 8;             // frames of the window used by the start (count; <= the estimator's
                              // max_keyframes)
  int attempt_stride = 2;     // try every this many frames (count)
  int refinement_rounds = 4;  // window optimizations after the alignment (count)
  BootstrapOptions bootstrap;
  AlignmentOptions alignment;  // estimate_scale is set from the rig (mono: true)

  core::Status Validate() const;
};

// The prior that fixes the gauge and the starting uncertainty (1 sigma).
struct InitialPriorOptions {
  double position_sigma_m = 1e-3;
  double yaw_sigma_rad = 1e-3;
  double tilt_sigma_rad = 0.03;
  double velocity_sigma_mps = 0.2;
  double velocity_sigma_mono_mps = 1.0;  // mono's start velocity carries its scale error
  double gyro_bias_sigma_radps = 5e-3;
  double accel_bias_sigma_mps2 = 0.2;

  core::Status Validate() const;
};

struct InitializerOptions {
  StaticStartOptions static_start;
  DynamicStartOptions dynamic_start;
  InitialPriorOptions prior;
  // A re-start continues from the last good state carried over the gap on the IMU, if the gap is
  // at most this long; after a longer one, from the last good pose itself (s). After a 3 s gap at
  // ~1.5 m/s (long_run_test) the new segment was 0.2 m off the mission frame's truth, 3.8 m from
  // the last good pose itself.
  double max_dead_reckoning_s = 5.0;

  core::Status Validate() const;
};

// The last state tracking produced: where a re-start continues from.
struct TrackedState {
  core::TimeNs t_ns = 0;
  NavState state;
};

class Initializer {
 public:
  // Errors: invalid rig or options.
  static core::Expected<Initializer> Create(const sensors::Rig& rig,
                                            const InitializerOptions& options,
                                            const LandmarkOptions& landmarks);

  // Buffers `frame` and tries to start. True when it started: `window` then holds the start's
  // keyframes, their landmarks and the gauge prior, and the buffer is empty. `imu` must cover
  // the buffer; `last_good` is where a re-start continues from (nullopt before the first start);
  // `optimizer` refines a dynamic start.
  bool TryStart(PendingFrame frame, const ImuBuffer& imu,
                const std::optional<TrackedState>& last_good, WindowOptimizer* optimizer,
                WindowState* window);
  // Forgets the buffer (tracking was lost: the next start begins afresh).
  void Reset();
  // The oldest IMU sample a later start may still read, `newest_t_ns` being the newest frame's
  // time.
  core::TimeNs ImuNeededFrom(core::TimeNs newest_t_ns,
                             const std::optional<TrackedState>& last_good) const;

 private:
  Initializer(const sensors::Rig& rig, const InitializerOptions& options,
              const LandmarkOptions& landmarks);

  Eigen::Vector3d GravityM() const { return {0.0, 0.0, -rig_.imu.gravity_mps2}; }
  double DynamicWindowS() const {
    return rig_.cameras.size() < 2 ? options_.dynamic_start.mono_window_s
                                   : options_.dynamic_start.window_s;
  }
  bool TryStatic(const PendingFrame& frame, const ImuBuffer& imu,
                 const std::optional<TrackedState>& last_good, WindowState* window) const;
  bool TryDynamic(const ImuBuffer& imu, const std::optional<TrackedState>& last_good,
                  WindowOptimizer* optimizer, WindowState* window) const;
  // Places states from a start in M: the continuation of the last good trajectory. `t_ns`: the
  // time of the start's first frame.
  core::SE3 ContinuityTransform(core::TimeNs t_ns, const ImuBuffer& imu,
                                const std::optional<TrackedState>& last_good) const;
  std::unique_ptr<LinearPrior> MakeInitialPrior(WindowFrame* frame) const;

  sensors::Rig rig_;
  InitializerOptions options_;
  LandmarkOptions landmarks_;
  std::deque<PendingFrame> frames_;  // the buffer, oldest first
  int frames_since_attempt_ = 0;     // of the dynamic start
};

}  // namespace longmap::vio
