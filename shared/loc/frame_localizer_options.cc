#include "shared/loc/frame_localizer_options.h"

namespace longmap::loc {

const char* KeypointSourceName(KeypointSource source) {
  switch (source) {
    case KeypointSource::kTracked: return "tracked";
    case KeypointSource::kDetected: return "detected";
  }
  return "unknown";
}

core::Expected<KeypointSource> KeypointSourceFromName(const std::string& name) {
  for (KeypointSource source : {KeypointSource::kTracked, KeypointSource::kDetected}) {
    if (name == KeypointSourceName(source)) return source;
  }
  return core::InvalidArgument("keypoint source must be 'tracked' or 'detected', got '" + name +
                               "'");
}

core::Status FrameLocalizerOptions::Validate() const {
  if (camera_index < 0) {
    return core::InvalidArgument("camera_index: must be >= 0, got " +
                                 std::to_string(camera_index));
  }
  if (max_keypoints < 1) {
    return core::InvalidArgument("max_keypoints: must be >= 1, got " +
                                 std::to_string(max_keypoints));
  }
  // Fewer than 3 bearings cannot give a pose.
  if (min_keypoints < 3 || min_keypoints > max_keypoints) {
    return core::InvalidArgument("min_keypoints: must be in [3, max_keypoints = " +
                                 std::to_string(max_keypoints) + "], got " +
                                 std::to_string(min_keypoints));
  }
  LONGMAP_RETURN_IF_ERROR(detector.Validate().WithContext("detector"));
  LONGMAP_RETURN_IF_ERROR(brisk.Validate().WithContext("brisk"));
  return localizer.Validate();
}

}  // namespace longmap::loc
