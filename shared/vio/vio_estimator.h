#pragma once

// The VIO core: a single-threaded, synchronous sliding-window visual-inertial estimator with a
// narrow API (OKVIS2's ViInterface, Basalt's estimator): feed IMU samples with AddImu, then each
// frame's observations with AddFrame, which returns the state at that frame. The products run it
// inside the VIO engine (odometry.h), which pairs it with the visual front end; threads, queues
// and back-pressure belong to the caller (daemon/).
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
// Initialization (initializer.h, which the estimator owns): static when the IMU and the tracks
// say the rig is still, else dynamic (visual bootstrap + visual-inertial alignment); the mission
// frame M is gravity aligned.
// Failure handling (HealthCheckOptions): too few tracked landmarks for too long, an implausible
// (or non-finite) speed or bias, an IMU term whose chi2 stays far beyond its distribution, or no
// valid IMU term at all (ImuPreintegration::SqrtInformation: an IMU gap) -> the frame is
// reported kLost, the window is cleared, and initialization starts again, continuing from the
// last good state so that the trajectory stays in one mission frame.

#include <memory>
#include <optional>
#include <vector>

#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/sensors/rig.h"
#include "shared/vio/imu_buffer.h"
#include "shared/vio/initializer.h"
#include "shared/vio/keyframe_selector.h"
#include "shared/vio/state_covariance.h"
#include "shared/vio/vio_types.h"
#include "shared/vio/window_landmarks.h"
#include "shared/vio/window_optimizer.h"
#include "shared/vio/window_state.h"

namespace longmap::vio {

// When tracking counts as lost (the class comment's failure handling).
struct HealthCheckOptions {
  int min_tracked_landmarks = 8;     // fewer in a frame counts as a weak frame (count)
  int max_weak_frames = 10;          // consecutive weak frames before tracking is lost (count)
  double max_speed_mps = 30.0;       // a faster state is implausible (m/s)
  double max_gyro_bias_radps = 0.3;  // a larger gyro bias is implausible (rad/s)
  double max_accel_bias_mps2 = 3.0;  // a larger accel bias is implausible (m/s^2)
  double max_imu_chi2 = 500.0;       // chi2 (15 dof) of the newest IMU term that counts as bad
  int max_bad_imu_frames = 3;        // consecutive bad frames before tracking is lost (count)

  core::Status Validate() const;
};

struct VioEstimatorOptions {
  int max_keyframes = 10;         // keyframes in the window (count)
  double default_sigma_px = 1.0;  // pixel noise when an observation gives none (px)
  // VioResult::covariance (state_covariance.h): a window marginal per keyframe, in the frame after
  // it (~11 ms on a 60 s stereo session; p99 per frame 19.3 -> 22.6 ms). `longmap ingest` needs
  // none and turns it off.
  bool compute_covariance = true;
  KeyframeOptions keyframes;
  WindowOptimizerOptions optimizer;
  LandmarkOptions landmarks;
  HealthCheckOptions health;

  core::Status Validate() const;
};

// Both option sets of the estimator, and what ties them: a dynamic start's frames all become
// keyframes of the window.
core::Status ValidateEstimatorOptions(const VioEstimatorOptions& options,
                                      const InitializerOptions& init);

class VioEstimator {
 public:
  // `clock` times the frames (VioResult::timing); nullptr: the host's monotonic clock. Errors:
  // invalid rig or options, or a dynamic start of more frames than the window holds.
  static core::Expected<VioEstimator> Create(const sensors::Rig& rig,
                                             const VioEstimatorOptions& options,
                                             const InitializerOptions& init = {},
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
  VioEstimator(const sensors::Rig& rig, const VioEstimatorOptions& options, Initializer initializer,
               const core::Clock* clock);

  Eigen::Vector3d GravityM() const { return {0.0, 0.0, -rig_.imu.gravity_mps2}; }
  void PruneImu();

  VioResult Initialize(PendingFrame frame);
  VioResult Track(PendingFrame frame);
  FailureReason CheckHealth(const WindowFrame& frame, const SolveSummary& summary, int num_tracked);
  // The kLost result of the frame at t_ns, after which the estimator resets.
  VioResult Lose(core::TimeNs t_ns, FailureReason failure, double solve_ms,
                 double marginalization_ms);
  void Reset();
  VioResult MakeResult(const WindowFrame& frame, int num_tracked) const;

  sensors::Rig rig_;
  VioEstimatorOptions options_;
  const core::Clock* clock_;
  std::unique_ptr<WindowState> window_;  // heap: parameter blocks keep their addresses on move
  WindowOptimizer optimizer_;
  StateCovarianceTracker covariance_;
  Initializer initializer_;

  ImuBuffer imu_;
  int64_t next_frame_id_ = 1;
  core::TimeNs last_frame_t_ns_ = 0;
  bool tracking_ = false;
  int weak_frames_ = 0;
  int bad_imu_frames_ = 0;
  int num_resets_ = 0;
  bool marginalization_pending_ = false;  // the oldest keyframe waits for the next frame
  bool covariance_pending_ = false;       // so does the newest keyframe's marginal
  double pending_marginalization_ms_ = 0.0;  // RunPendingWork's, for the next frame's timing
  double pending_covariance_ms_ = 0.0;
  std::optional<TrackedState> last_good_;
};

}  // namespace longmap::vio
