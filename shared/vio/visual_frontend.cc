#include "shared/vio/visual_frontend.h"

#include <algorithm>
#include <limits>
#include <string>

#include "shared/core/so3.h"

namespace longmap::vio {
namespace {

// Samples older than this before the newest frame are no longer needed (ns): frames come at
// >= 1 Hz, and a longer gap only loses the rotation seed, not correctness.
constexpr core::TimeNs kImuKeepNs = core::kNsPerSecond;

}  // namespace

core::Status VisualFrontendOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(tracker.Validate());
  return stereo.Validate();
}

Eigen::Matrix3d IntegrateGyroRotation(const std::deque<sensors::ImuSample>& samples,
                                      core::TimeNs t0_ns, core::TimeNs t1_ns,
                                      const Eigen::Vector3d& gyro_bias_radps) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (samples.empty() || t1_ns <= t0_ns) return q.toRotationMatrix();
  constexpr core::TimeNs kNever = std::numeric_limits<core::TimeNs>::max();
  for (size_t k = 0; k < samples.size(); ++k) {
    // Sample k holds over [t_k, t_k+1); the first one also before it, the last one after it.
    const core::TimeNs begin = k == 0 ? -kNever : samples[k].t_ns;
    const core::TimeNs end = k + 1 < samples.size() ? samples[k + 1].t_ns : kNever;
    const core::TimeNs overlap = std::min(end, t1_ns) - std::max(begin, t0_ns);
    if (overlap <= 0) continue;
    q = q * core::ExpSO3((samples[k].gyro_radps - gyro_bias_radps) * core::NsToSeconds(overlap));
  }
  return q.normalized().toRotationMatrix();
}

core::Expected<std::unique_ptr<VisualFrontend>> VisualFrontend::Create(
    const sensors::Rig& rig, const VisualFrontendOptions& options) {
  LONGMAP_RETURN_IF_ERROR(rig.Validate());
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  std::unique_ptr<VisualFrontend> f(new VisualFrontend(rig, options));
  f->track_ids_ = std::make_unique<features::TrackIdGenerator>();
  LONGMAP_ASSIGN_OR_RETURN(features::FeatureTracker tracker,
                           features::FeatureTracker::Create(rig.cameras[0].camera, options.tracker,
                                                            f->track_ids_.get()));
  f->tracker_.emplace(std::move(tracker));
  if (rig.cameras.size() >= 2) {
    LONGMAP_ASSIGN_OR_RETURN(features::StereoMatcher stereo,
                             features::StereoMatcher::FromRig(rig, 0, 1, options.stereo));
    f->stereo_.emplace(std::move(stereo));
  }
  return f;
}

void VisualFrontend::AddImu(const sensors::ImuSample& sample) {
  if (!imu_.empty() && sample.t_ns <= imu_.back().t_ns) return;
  imu_.push_back(sample);
}

core::Expected<FrameObservations> VisualFrontend::Process(core::TimeNs t_ns,
                                                          const std::vector<cv::Mat>& images) {
  const size_t needed = stereo_ ? 2 : 1;
  if (images.size() < needed) {
    return core::InvalidArgument("VisualFrontend::Process: t_ns=" + std::to_string(t_ns) + ": " +
                                 std::to_string(images.size()) + " images, need " +
                                 std::to_string(needed));
  }
  if (last_t_ns_ && t_ns <= *last_t_ns_) {
    return core::InvalidArgument("VisualFrontend::Process: t_ns=" + std::to_string(t_ns) +
                                 " is not after the previous frame's " +
                                 std::to_string(*last_t_ns_));
  }
  std::optional<Eigen::Matrix3d> R_Ccur_Cprev;
  if (options_.gyro_prediction && last_t_ns_) {
    const Eigen::Matrix3d R_Iprev_Icur =
        IntegrateGyroRotation(imu_, *last_t_ns_, t_ns, gyro_bias_radps_);
    const Eigen::Matrix3d R_I_C = rig_.cameras[0].T_I_C.R();
    R_Ccur_Cprev = R_I_C.transpose() * R_Iprev_Icur.transpose() * R_I_C;
  }
  LONGMAP_ASSIGN_OR_RETURN(stats_.tracking,
                           tracker_->Process(images[0], R_Ccur_Cprev ? &*R_Ccur_Cprev : nullptr));
  last_t_ns_ = t_ns;
  while (imu_.size() > 1 && imu_[1].t_ns < t_ns - kImuKeepNs) imu_.pop_front();

  FrameObservations frame;
  frame.t_ns = t_ns;
  frame.cameras.resize(rig_.cameras.size());
  const features::FrameFeatures& left = tracker_->features();
  frame.cameras[0].reserve(left.size());
  for (size_t i = 0; i < left.size(); ++i) {
    frame.cameras[0].push_back(
        {left.track_ids[i].value(), Eigen::Vector2d(left.points_px[i].x, left.points_px[i].y), 0.0});
  }
  right_ = StereoFeatures();
  stats_.num_stereo_matches = 0;
  stats_.num_stereo_seeded = 0;
  stats_.num_stereo_seed_fallbacks = 0;
  if (stereo_ && left.size() > 0) {
    LONGMAP_ASSIGN_OR_RETURN(const features::ImagePyramid right_pyramid,
                             features::ImagePyramid::Build(images[1], options_.tracker.pyramid));
    // A track matched in the previous frame starts at its previous disparity (stereo_matcher.h).
    seeds_.assign(left.size(), cv::Point2f(std::numeric_limits<float>::quiet_NaN(),
                                           std::numeric_limits<float>::quiet_NaN()));
    for (size_t i = 0; i < left.size(); ++i) {
      const auto it = disparity_px_.find(left.track_ids[i].value());
      if (it != disparity_px_.end()) seeds_[i] = left.points_px[i] + it->second;
    }
    LONGMAP_ASSIGN_OR_RETURN(const features::StereoMatches matches,
                             stereo_->Match(tracker_->pyramid(), right_pyramid, left.points_px,
                                            left.bearings, &seeds_));
    disparity_px_.clear();
    frame.cameras[1].reserve(static_cast<size_t>(matches.num_matched));
    for (size_t i = 0; i < left.size(); ++i) {
      if (!matches.matched(i)) continue;
      right_.track_ids.push_back(left.track_ids[i]);
      right_.points_px.push_back(matches.points_right[i]);
      disparity_px_.emplace(left.track_ids[i].value(), matches.points_right[i] - left.points_px[i]);
      frame.cameras[1].push_back(
          {left.track_ids[i].value(),
           Eigen::Vector2d(matches.points_right[i].x, matches.points_right[i].y), 0.0});
    }
    stats_.num_stereo_matches = matches.num_matched;
    stats_.num_stereo_seeded = matches.num_seeded;
    stats_.num_stereo_seed_fallbacks = matches.num_seed_fallbacks;
  }
  return frame;
}

}  // namespace longmap::vio
