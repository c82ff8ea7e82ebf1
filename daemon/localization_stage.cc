#include "daemon/localization_stage.h"

#include <cstring>

#include "shared/core/log.h"

namespace longmap::daemon {

core::Expected<std::unique_ptr<LocalizationStage>> LocalizationStage::Create(
    const sensors::Rig& rig, const Options& options, const core::Clock* clock) {
  LONGMAP_RETURN_IF_ERROR(options.localizer.Validate());
  LONGMAP_RETURN_IF_ERROR(options.brisk.Validate());
  if (options.camera_index < 0 || options.camera_index >= static_cast<int>(rig.cameras.size())) {
    return core::InvalidArgument("localization camera " + std::to_string(options.camera_index) +
                                 " is not in the rig (" + std::to_string(rig.cameras.size()) +
                                 " cameras)");
  }
  return std::unique_ptr<LocalizationStage>(
      new LocalizationStage(rig.cameras[static_cast<size_t>(options.camera_index)], options,
                            clock != nullptr ? clock : &core::MonotonicClock::Instance()));
}

core::Expected<uint32_t> LocalizationStage::Install(LocalizationMapHandle map) {
  if (map.index == nullptr || map.index->size() == 0) {
    return core::InvalidArgument(map.description + ": the map has no localization index");
  }
  if (map.p_G_landmarks.size() < map.index->landmark_bound()) {
    return core::Corrupt(map.description + ": " + std::to_string(map.p_G_landmarks.size()) +
                         " landmark positions, the index refers to " +
                         std::to_string(map.index->landmark_bound()));
  }
  // Creating a Localizer validates the rest; do it here so a bad map is rejected before the swap.
  LONGMAP_RETURN_IF_ERROR(
      loc::Localizer::Create(map.index, map.p_G_landmarks, options_.localizer, clock_).status());
  std::lock_guard<std::mutex> lock(mutex_);
  pending_ = std::make_unique<LocalizationMapHandle>(std::move(map));
  pending_generation_ = next_generation_++;
  return pending_generation_;
}

bool LocalizationStage::has_map() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pending_ != nullptr || current_.index != nullptr;
}

void LocalizationStage::SwapInPendingMap() {
  std::unique_ptr<LocalizationMapHandle> pending;
  uint32_t generation = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending = std::move(pending_);
    generation = pending_generation_;
  }
  if (!pending) return;
  auto localizer =
      loc::Localizer::Create(pending->index, pending->p_G_landmarks, options_.localizer, clock_);
  LONGMAP_CHECK(localizer.ok(), "a map validated by Install no longer makes a Localizer");
  localizer_.reset();  // before the old map it points into goes
  current_ = std::move(*pending);
  current_generation_ = generation;
  localizer_.emplace(std::move(localizer).value());
  LONGMAP_LOG_INFO("localization map {} in use: {}", generation, current_.description);
}

LocalizationQueryOutcome LocalizationStage::QueryImage(const cv::Mat& image,
                                                       std::span<const cv::Point2f> points) {
  const core::TimeNs start_ns = clock_->NowNs();
  bearings_.clear();
  descriptors_.clear();
  const std::vector<cv::Point2f> pts(points.begin(), points.end());
  auto described = brisk_.Describe(image, pts);
  if (described.ok()) {
    const features::BriskDescriptors& d = *described;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!d.valid[i]) continue;
      Eigen::Vector3d bearing;
      if (!camera_.camera.Unproject(Eigen::Vector2d(pts[i].x, pts[i].y), &bearing)) continue;
      loc::Descriptor descriptor;
      std::memcpy(descriptor.bytes.data(), d.descriptors.ptr<uint8_t>(static_cast<int>(i)),
                  loc::kDescriptorBytes);
      bearings_.push_back(bearing.normalized());
      descriptors_.push_back(descriptor);
    }
  } else {
    LONGMAP_LOG_WARN("localization: BRISK failed: {}", described.status().ToString());
  }
  const double describe_ms = core::NsToMilliseconds(clock_->NowNs() - start_ns);
  LocalizationQueryOutcome outcome = QueryDescriptors(bearings_, descriptors_);
  outcome.describe_ms = describe_ms;
  return outcome;
}

LocalizationQueryOutcome LocalizationStage::QueryDescriptors(
    std::span<const Eigen::Vector3d> bearings_C, std::span<const loc::Descriptor> descriptors) {
  SwapInPendingMap();
  LocalizationQueryOutcome outcome;
  outcome.num_keypoints = static_cast<int>(descriptors.size());
  outcome.map_generation = current_generation_;
  if (!localizer_ || outcome.num_keypoints < options_.min_keypoints) return outcome;
  loc::LocalizationQuery query;
  query.bearings_C = bearings_C;
  query.descriptors = descriptors;
  query.focal_length_px = camera_.camera.MeanFocalLength();
  query.T_I_C = camera_.T_I_C;
  outcome.result = localizer_->Localize(query);
  outcome.queried = true;
  return outcome;
}

}  // namespace longmap::daemon
