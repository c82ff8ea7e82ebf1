#pragma once

// The image side of VIO (vio::Odometry owns it): per frame, KLT tracks in camera 0, seeded by the
// gyro's rotation since the previous frame, and, when the rig has a second camera, their stereo
// matches in camera 1 (a stereo match carries its left track's id), turned into the estimator's
// input vio::FrameObservations. Synchronous and single-threaded, like the estimator it feeds.
// A track stereo-matched in the previous frame seeds its stereo search with that frame's
// disparity (stereo_matcher.h: a shallower, cheaper search, the full one as the fallback).
//
// The gyro prediction subtracts the gyro bias the caller last set (SetGyroBias, from the
// estimator's state): the 2-point RANSAC takes that rotation as known, and an uncorrected bias of
// 0.01 rad/s over 50 ms is 0.03 deg, ~0.2 px at f = 460 px: small, but it eats the 1 px inlier
// threshold's margin on every frame.
//
// R_Iprev_Icur integrates the samples as a zero-order hold (each held until the next):
//   R <- R * Exp((w_k - b_g) * dt_k),
// and the camera rotation is p_Ccur = R_C_I * R_Iprev_Icur^T * R_I_C * p_Cprev.

#include <deque>
#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "shared/core/status.h"
#include "shared/features/feature_tracker.h"
#include "shared/features/image_pyramid.h"
#include "shared/features/stereo_matcher.h"
#include "shared/features/track_id.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"
#include "shared/vio/vio_types.h"

namespace longmap::vio {

struct VisualFrontendOptions {
  features::FeatureTrackerOptions tracker;
  features::StereoMatcherOptions stereo;
  bool gyro_prediction = true;  // seed KLT and the 2-point RANSAC with the gyro's rotation

  core::Status Validate() const;
};

// What camera 1 saw of camera 0's tracks in the latest frame.
struct StereoFeatures {
  std::vector<features::TrackId> track_ids;
  std::vector<cv::Point2f> points_px;

  size_t size() const { return track_ids.size(); }
};

struct FrontendStats {
  features::TrackingStats tracking;
  int num_stereo_matches = 0;
  int num_stereo_seeded = 0;          // searched from the track's previous disparity
  int num_stereo_seed_fallbacks = 0;  // of those, searched again from the depth prior
};

// R_Iprev_Icur from t0 to t1 by the zero-order hold above; identity when t1 <= t0 or no sample.
Eigen::Matrix3d IntegrateGyroRotation(const std::deque<sensors::ImuSample>& samples,
                                      core::TimeNs t0_ns, core::TimeNs t1_ns,
                                      const Eigen::Vector3d& gyro_bias_radps);

class VisualFrontend {
 public:
  // Errors: invalid rig or options.
  static core::Expected<std::unique_ptr<VisualFrontend>> Create(
      const sensors::Rig& rig, const VisualFrontendOptions& options);

  // Samples in time order (a repeated or older timestamp is ignored: the first one wins).
  void AddImu(const sensors::ImuSample& sample);
  void SetGyroBias(const Eigen::Vector3d& gyro_bias_radps) { gyro_bias_radps_ = gyro_bias_radps; }

  // images[c] is rig camera c (CV_8UC1, that camera's size); t_ns on the IMU clock, increasing.
  // Cameras past the second are not read (their lists in the output stay empty).
  core::Expected<FrameObservations> Process(core::TimeNs t_ns, const std::vector<cv::Mat>& images);

  // The latest frame's camera-0 tracks and their camera-1 matches.
  const features::FrameFeatures& left() const { return tracker_->features(); }
  const StereoFeatures& right() const { return right_; }
  const FrontendStats& stats() const { return stats_; }
  bool stereo() const { return stereo_.has_value(); }

 private:
  VisualFrontend(const sensors::Rig& rig, const VisualFrontendOptions& options)
      : rig_(rig), options_(options) {}

  sensors::Rig rig_;
  VisualFrontendOptions options_;
  std::unique_ptr<features::TrackIdGenerator> track_ids_;  // the tracker keeps a pointer to it
  std::optional<features::FeatureTracker> tracker_;
  std::optional<features::StereoMatcher> stereo_;
  std::deque<sensors::ImuSample> imu_;
  Eigen::Vector3d gyro_bias_radps_ = Eigen::Vector3d::Zero();
  std::optional<core::TimeNs> last_t_ns_;
  StereoFeatures right_;
  std::unordered_map<uint64_t, cv::Point2f> disparity_px_;  // track id -> right - left (px) of
                                                            // the previous frame's matches
  std::vector<cv::Point2f> seeds_;                          // scratch, one per left feature
  FrontendStats stats_;
};

}  // namespace longmap::vio
