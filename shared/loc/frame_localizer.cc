#include "shared/loc/frame_localizer.h"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <string>

#include "shared/core/check.h"
#include "shared/core/log.h"

namespace longmap::loc {

std::vector<uint32_t> LongestTracksFirst(std::span<const int> track_lengths, size_t max_count) {
  std::vector<uint32_t> order(track_lengths.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return track_lengths[a] > track_lengths[b]; });
  if (order.size() > max_count) order.resize(max_count);
  return order;
}

core::Expected<std::unique_ptr<FrameLocalizer>> FrameLocalizer::Create(
    const sensors::Rig& rig, const FrameLocalizerOptions& options, const core::Clock* clock) {
  LONGMAP_RETURN_IF_ERROR(options.Validate().WithContext("localizer"));
  if (options.camera_index >= static_cast<int>(rig.cameras.size())) {
    return core::InvalidArgument("localization camera " + std::to_string(options.camera_index) +
                                 " is not in the rig (" + std::to_string(rig.cameras.size()) +
                                 " cameras)");
  }
  return std::unique_ptr<FrameLocalizer>(
      new FrameLocalizer(rig.cameras[static_cast<size_t>(options.camera_index)], options,
                         clock != nullptr ? clock : &core::MonotonicClock::Instance()));
}

core::Expected<uint32_t> FrameLocalizer::Install(LocalizationMapHandle map) {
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
      Localizer::Create(map.index, map.p_G_landmarks, options_.localizer, clock_).status());
  std::lock_guard<std::mutex> lock(mutex_);
  pending_ = std::make_unique<LocalizationMapHandle>(std::move(map));
  pending_generation_ = next_generation_++;
  return pending_generation_;
}

bool FrameLocalizer::has_map() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pending_ != nullptr || current_.index != nullptr;
}

void FrameLocalizer::SwapInPendingMap() {
  std::unique_ptr<LocalizationMapHandle> pending;
  uint32_t generation = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending = std::move(pending_);
    generation = pending_generation_;
  }
  if (!pending) return;
  auto localizer =
      Localizer::Create(pending->index, pending->p_G_landmarks, options_.localizer, clock_);
  LONGMAP_CHECK(localizer.ok(), "a map validated by Install no longer makes a Localizer");
  localizer_.reset();  // before the old map it points into goes
  current_ = std::move(*pending);
  current_generation_ = generation;
  localizer_.emplace(std::move(localizer).value());
  LONGMAP_LOG_INFO("localization map {} in use: {}", generation, current_.description);
}

core::Expected<FrameLocalization> FrameLocalizer::Localize(const FrameQuery& frame) {
  if (frame.image.empty() || frame.image.type() != CV_8UC1) {
    return core::InvalidArgument("localizer: camera " + camera_.label +
                                 ": expected a non-empty 8-bit grey image");
  }
  LONGMAP_CHECK(frame.tracked_px.size() == frame.track_lengths.size(),
                "one track length per tracked point");
  const core::TimeNs start_ns = clock_->NowNs();
  const bool tracked = options_.keypoints == KeypointSource::kTracked && !frame.tracked_px.empty();
  if (tracked) {
    keypoints_.clear();
    for (uint32_t i :
         LongestTracksFirst(frame.track_lengths, static_cast<size_t>(options_.max_keypoints))) {
      keypoints_.emplace_back(frame.tracked_px[i], options_.brisk.keypoint_size_px);
    }
  } else {
    LONGMAP_ASSIGN_OR_RETURN(keypoints_, detector_.Detect(frame.image, {}));
  }
  const core::TimeNs detected_ns = clock_->NowNs();

  LONGMAP_ASSIGN_OR_RETURN(const features::BriskDescriptors described,
                           brisk_.Describe(frame.image, keypoints_));
  pixels_.clear();
  descriptors_.clear();
  for (size_t k = 0; k < keypoints_.size(); ++k) {
    if (!described.valid[k]) continue;
    pixels_.emplace_back(keypoints_[k].pt.x, keypoints_[k].pt.y);
    Descriptor descriptor;
    std::memcpy(descriptor.bytes.data(), described.descriptors.ptr<uint8_t>(static_cast<int>(k)),
                kDescriptorBytes);
    descriptors_.push_back(descriptor);
  }
  BearingsFromPixels(camera_.camera, pixels_, &bearings_, &bearing_valid_);
  // Keypoints the model cannot invert are dropped (their bearing is a placeholder).
  size_t kept = 0;
  for (size_t k = 0; k < bearings_.size(); ++k) {
    if (!bearing_valid_[k]) continue;
    bearings_[kept] = bearings_[k];
    descriptors_[kept] = descriptors_[k];
    ++kept;
  }
  bearings_.resize(kept);
  descriptors_.resize(kept);
  const core::TimeNs described_ns = clock_->NowNs();

  FrameLocalization out = LocalizeDescribed(bearings_, descriptors_);
  out.keypoints = tracked ? KeypointSource::kTracked : KeypointSource::kDetected;
  out.detect_ms = tracked ? 0.0 : core::NsToMilliseconds(detected_ns - start_ns);
  out.describe_ms = core::NsToMilliseconds(described_ns - (tracked ? start_ns : detected_ns));
  return out;
}

FrameLocalization FrameLocalizer::LocalizeDescribed(std::span<const Eigen::Vector3d> bearings_C,
                                                    std::span<const Descriptor> descriptors) {
  SwapInPendingMap();
  FrameLocalization out;
  out.num_keypoints = static_cast<int>(descriptors.size());
  out.map_generation = current_generation_;
  if (!localizer_ || out.num_keypoints < options_.min_keypoints) return out;
  LocalizationQuery query;
  query.bearings_C = bearings_C;
  query.descriptors = descriptors;
  query.focal_length_px = camera_.camera.MeanFocalLength();
  query.T_I_C = camera_.T_I_C;
  out.result = localizer_->Localize(query);
  out.queried = true;
  return out;
}

}  // namespace longmap::loc
