#include "daemon/keyframe_localization.h"

#include <string>
#include <vector>

namespace longmap::daemon {

core::Expected<loc::FrameLocalization> LocalizeKeyframe(const KeyframeFeaturesMsg& features,
                                                        loc::FrameLocalizer* localizer) {
  // Any process on the robot may publish on the topic: sizes are checked before they are used.
  const CameraImage& image = features.image;
  if (image.width <= 0 || image.height <= 0 || image.stride < image.width ||
      static_cast<size_t>(image.stride) * static_cast<size_t>(image.height) > kMaxImageBytes) {
    return core::InvalidArgument("keyframe " + std::to_string(features.sequence) + ": image " +
                                 std::to_string(image.width) + "x" + std::to_string(image.height) +
                                 " stride " + std::to_string(image.stride) + " does not fit");
  }
  if (features.count < 0 || features.count > kMaxKeypoints) {
    return core::InvalidArgument("keyframe " + std::to_string(features.sequence) + ": " +
                                 std::to_string(features.count) + " keypoints, at most " +
                                 std::to_string(kMaxKeypoints));
  }
  const cv::Mat view(image.height, image.width, CV_8UC1, const_cast<uint8_t*>(image.pixels),
                     static_cast<size_t>(image.stride));
  const size_t count = static_cast<size_t>(features.count);
  std::vector<cv::Point2f> points(count);
  std::vector<int> track_lengths(count);
  for (size_t i = 0; i < count; ++i) {
    points[i] = {features.u_px[i], features.v_px[i]};
    track_lengths[i] = features.track_lengths[i];
  }
  return localizer->Localize({view, points, track_lengths});
}

}  // namespace longmap::daemon
