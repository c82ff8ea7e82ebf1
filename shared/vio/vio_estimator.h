#pragma once

// The VIO core: a single-threaded, synchronous sliding-window visual-inertial estimator with a
// narrow API (OKVIS2's ViInterface, Basalt's estimator): feed IMU samples with AddImu, then each
// frame's observations with AddFrame, which returns the state at that frame. Threads, queues and
// back-pressure belong to the caller (daemon/).
//
// Per frame while tracking:
//   1. preintegrate the IMU since the newest keyframe and predict the frame's state;
//   2. optimize the window (keyframes + this frame): prior, IMU terms, reprojection terms;
//   3. drop observations the solution cannot explain; check health (failure handling below);
//   4. keyframe? (keyframe_selector.h) Yes: anchor new landmarks in it, triangulate pending ones,
//      and marginalize the oldest keyframe when the window is full. No: the frame leaves the
//      window with its visual terms (VINS / OKVIS), so the next frame's IMU term starts at the
//      newest keyframe again.
// The marginalization a keyframe calls for runs at the start of the next frame, before anything
// else: the keyframe's state does not depend on it (the window was solved before), and a keyframe
// already carries the window solve, so its frame was the slowest by the marginalization's cost
// (up to 30-40 ms when all the landmarks of the oldest keyframe go at once), while the frame
// after it is usually a cheap newest-frame solve. Until then the window holds max_keyframes + 1
// keyframes.
// Initialization (initialization.h): static when the IMU says the rig is still, else dynamic
// (visual bootstrap + visual-inertial alignment) once init_window_s of frames are in. The mission
// frame M is gravity aligned; the first initialization puts the body at the origin with yaw 0.
// Failure handling: too few tracked landmarks for too long, an implausible speed or bias, or
// an IMU term whose chi2 stays far beyond its distribution -> the frame is reported kLost, the
// window is cleared, and initialization starts again. A re-initialization continues from the
// last good position and yaw, carried over the gap on the IMU (max_reinit_dead_reckoning_s), so
// the trajectory stays in one mission frame.

#include <deque>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/sensors/rig.h"
#include "shared/vio/initialization.h"
#include "shared/vio/keyframe_selector.h"
#include "shared/vio/state_covariance.h"
#include "shared/vio/vio_types.h"
#include "shared/vio/visual_bootstrap.h"
#include "shared/vio/window_landmarks.h"
#include "shared/vio/window_optimizer.h"
#include "shared/vio/window_state.h"

namespace longmap::vio {

struct VioOptions {
  int max_keyframes = 10;         // keyframes in the window (count)
  double default_sigma_px = 1.0;  // pixel noise when an observation gives none (px)
  KeyframeOptions keyframes;
  WindowOptimizerOptions optimizer;
  LandmarkOptions landmarks;
  // VioResult::covariance (state_covariance.h): a window marginal per keyframe, in the frame after
  // it (~11 ms on a 60 s stereo session; p99 per frame 19.3 -> 22.6 ms). `longmap ingest` needs
  // none and may skip it.
  bool compute_covariance = true;

  // Initialization.
  StaticInitOptions static_init;
  double static_window_s = 0.5;      // IMU span that must look still for a static start (s)
  double max_still_motion_px = 2.0;  // median image motion of the tracks over that span (px;
                                     // two observations' noise alone moves ~1.4 sigma)
  double init_window_s = 1.0;        // frames spanned by a dynamic start (s)
  // Mono needs more: its scale is seen only through accelerations, which a short, smooth start
  // barely has (at constant velocity s and v trade off exactly), and the alignment ignores the
  // accel bias, whose error relative to the excitation becomes the scale's.
  double mono_init_window_s = 2.0;        // (s)
  double min_init_accel_std_mps2 = 0.25;  // excitation a mono dynamic start needs: RMS spread of
                                          // the accel vectors over its window (m/s^2, VINS-Mono's)
  int init_frames = 8;                    // frames of it used by the dynamic start (count)
  int init_attempt_stride = 2;            // try the dynamic start every this many frames (count)
  int init_refinement_rounds = 4;         // window optimizations of the dynamic start (count)
  BootstrapOptions bootstrap;
  AlignmentOptions alignment;  // estimate_scale is set from the rig (mono: true)
  // The prior that fixes the gauge and the starting uncertainty (1 sigma).
  double prior_position_sigma_m = 1e-3;
  double prior_yaw_sigma_rad = 1e-3;
  double prior_tilt_sigma_rad = 0.03;
  double prior_velocity_sigma_mps = 0.2;
  double prior_velocity_sigma_mono_mps = 1.0;  // mono's start velocity carries its scale error
  double prior_gyro_bias_sigma_radps = 5e-3;
  double prior_accel_bias_sigma_mps2 = 0.2;

  // Failure detection.
  int min_tracked_landmarks = 8;  // fewer in a frame counts as a weak frame (count)
  int max_weak_frames = 10;       // consecutive weak frames before tracking is lost
  double max_speed_mps = 30.0;
  double max_gyro_bias_radps = 0.3;
  double max_accel_bias_mps2 = 3.0;
  double max_imu_chi2 = 500.0;  // chi2 (15 dof) of the newest IMU term counts as bad
  int max_bad_imu_frames = 3;   // consecutive bad frames before tracking is lost
  // A re-initialization continues from the last good state carried over the gap on the IMU, if
  // the gap is at most this long; after a longer one, from the last good pose itself (s). After
  // a 3 s gap at ~1.5 m/s (long_run_test) the new segment was 0.2 m off the mission frame's
  // truth, 3.8 m from the last good pose itself.
  double max_reinit_dead_reckoning_s = 5.0;

  core::Status Validate() const;
};

class VioEstimator {
 public:
  // `clock` times the frames (VioResult::timing); nullptr: the host's monotonic clock.
  static core::Expected<VioEstimator> Create(const sensors::Rig& rig, const VioOptions& options,
                                             const core::Clock* clock = nullptr);

  // Samples must come in time order, before the frames they cover.
  core::Status AddImu(const sensors::ImuSample& sample);
  // One result per frame; an error only for malformed input (camera count, track id 0,
  // non-finite pixel, time not after the previous frame).
  core::Expected<VioResult> AddFrame(const FrameObservations& frame);
  // The work a keyframe leaves for later (the marginalization of the oldest keyframe and the new
  // keyframe's marginal covariance: the class comment says why it waits). AddFrame runs it first
  // if it is still pending; a real-time caller runs it right after publishing a keyframe's
  // result, in the gap before the next frame, so no frame's latency carries it. Its times are
  // reported in the next frame's VioTiming.
  void RunPendingWork();

  VioStatus status() const { return tracking_ ? VioStatus::kTracking : VioStatus::kInitializing; }
  const WindowState& window() const { return *window_; }
  int num_resets() const { return num_resets_; }

 private:
  using ObservationSet = std::vector<std::unordered_map<uint64_t, Observation>>;
  struct PendingFrame {
    int64_t id;
    core::TimeNs t_ns;
    ObservationSet observations;
  };

  VioEstimator(const sensors::Rig& rig, const VioOptions& options, const core::Clock* clock);

  Eigen::Vector3d GravityM() const { return {0.0, 0.0, -rig_.imu.gravity_mps2}; }
  std::vector<sensors::ImuSample> SamplesBetween(core::TimeNs t0, core::TimeNs t1) const;
  ImuPreintegration Preintegrate(core::TimeNs t0, core::TimeNs t1, const NavState& from) const;
  void PruneImu();
  double InitWindowS() const {
    return rig_.cameras.size() < 2 ? options_.mono_init_window_s : options_.init_window_s;
  }

  VioResult Initialize(PendingFrame frame);
  bool TryStaticInit(const PendingFrame& frame);
  bool TryDynamicInit();
  // Places states from an initializer in M: the continuation of the last good trajectory.
  // `t_ns`: the time of the initializer's first frame.
  core::SE3 ContinuityTransform(core::TimeNs t_ns) const;
  std::unique_ptr<LinearPrior> MakeInitialPrior(WindowFrame* frame) const;

  VioResult Track(PendingFrame frame);
  FailureReason CheckHealth(const WindowFrame& frame, const SolveSummary& summary, int num_tracked);
  void Reset();
  VioResult MakeResult(const WindowFrame& frame, int num_tracked) const;

  sensors::Rig rig_;
  VioOptions options_;
  const core::Clock* clock_;
  std::unique_ptr<WindowState> window_;  // heap: parameter blocks keep their addresses on move
  WindowOptimizer optimizer_;
  StateCovarianceTracker covariance_;

  std::deque<sensors::ImuSample> imu_;
  std::deque<PendingFrame> init_frames_;
  int64_t next_frame_id_ = 1;
  core::TimeNs last_frame_t_ns_ = 0;
  bool tracking_ = false;
  int frames_since_init_attempt_ = 0;
  int weak_frames_ = 0;
  int bad_imu_frames_ = 0;
  int num_resets_ = 0;
  bool marginalization_pending_ = false;  // the oldest keyframe waits for the next frame
  bool covariance_pending_ = false;       // so does the newest keyframe's marginal
  double pending_marginalization_ms_ = 0.0;  // RunPendingWork's, for the next frame's timing
  double pending_covariance_ms_ = 0.0;
  std::optional<NavState> last_good_;
  core::TimeNs last_good_t_ns_ = 0;  // the time of last_good_
};

}  // namespace longmap::vio
