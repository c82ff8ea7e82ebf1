#pragma once

// The estimator's input and output, independent of any front end: a frame is, per camera of the
// rig, a list of (track id, pixel, optional pixel sigma). The front end (shared/features) fills it
// from its FeatureTracker / StereoMatcher output; the simulator fills it from projections.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "shared/core/time.h"
#include "shared/vio/imu_preintegration.h"

namespace longmap::vio {

struct FeatureObservation {
  uint64_t track_id = 0;  // != 0; the same physical point in every camera and frame of a track
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();  // pixel-centre convention of sensors::Camera
  double sigma_px = 0.0;  // standard deviation (px); <= 0: the estimator's default
};

struct FrameObservations {
  core::TimeNs t_ns = 0;  // IMU clock (rig time offset already applied)
  // cameras[c]: the observations in rig camera c; cameras.size() == number of rig cameras.
  std::vector<std::vector<FeatureObservation>> cameras;
};

enum class VioStatus : uint8_t {
  kInitializing,  // collecting data for (re)initialization: no state yet
  kTracking,      // the state is valid
  kLost,          // tracking failed on this frame; the estimator resets and reinitializes
};
const char* VioStatusName(VioStatus status);

// Why the last failure happened (kNone while tracking).
enum class FailureReason : uint8_t {
  kNone,
  kTooFewFeatures,    // fewer than min_tracked_landmarks for too many frames
  kImplausibleState,  // speed or a bias beyond its limit
  kInconsistentImu,   // the newest IMU term's chi2 far beyond its distribution
  kUnusableImu,       // the IMU since the newest keyframe gives no valid term (a gap: one sample)
  kSolverFailure,
};
const char* FailureReasonName(FailureReason reason);

struct VioTiming {
  double total_ms = 0.0;
  double solve_ms = 0.0;
  double marginalization_ms = 0.0;
  double covariance_ms = 0.0;  // StateCovarianceTracker (state_covariance.h)
};

struct VioResult {
  core::TimeNs t_ns = 0;
  VioStatus status = VioStatus::kInitializing;
  FailureReason failure = FailureReason::kNone;
  NavState state;  // valid when status == kTracking: T_M_I, v_M, biases
  bool is_keyframe = false;
  int num_tracked_landmarks = 0;  // landmarks with a factor in this frame
  int num_landmarks = 0;          // in the window
  int num_keyframes = 0;
  int num_resets = 0;  // reinitializations so far
  // Marginal covariance of the tracked state's [dp, dphi, dv] (9x9, in that order): dp (m) and dv
  // (m/s) in M, dphi (rad) the right (body-frame) perturbation R_M_I Exp(dphi) of
  // pose_manifold.h. Exact on keyframes, IMU-propagated (conservative) between them
  // (state_covariance.h). nullopt while not tracking, when VioEstimatorOptions::compute_covariance is
  // off, or when the window has no full-rank information on the state.
  std::optional<Matrix9d> covariance;
  VioTiming timing;
};

}  // namespace longmap::vio
