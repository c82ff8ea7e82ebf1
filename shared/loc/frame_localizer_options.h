#pragma once

// The localization engine's options tree (`localizer:` in config/daemon.yaml, read by
// frame_localizer_options_io.h for longmapd and `longmap localize` alike): where the query's
// keypoints come from, how they are described, and the Localizer's retrieval, covisibility and
// RANSAC. A robot's tuning is written once and both products run it.

#include <string>

#include "shared/core/status.h"
#include "shared/features/brisk_describer.h"
#include "shared/features/grid_detector.h"
#include "shared/loc/localizer.h"

namespace longmap::loc {

// The query's keypoints. kTracked: the caller's tracked features when it gives them (longmapd's
// VIO tracks: corners that survived KLT, the ones the map was built from), longest tracks first;
// a frame given without tracks is detected. kDetected: always GridDetector on the image, the
// tracks ignored, so the robot queries exactly what `longmap localize` (which has no tracks)
// queries offline.
enum class KeypointSource { kTracked, kDetected };
const char* KeypointSourceName(KeypointSource source);
core::Expected<KeypointSource> KeypointSourceFromName(const std::string& name);

struct FrameLocalizerOptions {
  int camera_index = 0;  // rig camera whose images are queried (index; longmapd: 0 only)
  KeypointSource keypoints = KeypointSource::kTracked;  // tracked | detected, see above
  int max_keypoints = 500;  // tracked keypoints queried per frame at most, longest tracks first
                            // (count); detected ones are budgeted by detector.max_features
  int min_keypoints = 30;   // a frame with fewer keypoints that have a descriptor and a bearing
                            // is not queried (count)
  features::GridDetectorOptions detector;  // keypoints of a frame without tracks (defaults:
                                           // ingest's, so a query finds the corners mapped)
  features::BriskDescriberOptions brisk;   // descriptors of the query keypoints
  LocalizerOptions localizer;  // retrieval, covisibility, ransac (ransac.focal_length_px is
                               // the camera's, set per query)

  // Messages name the field as its yaml key under `localizer:` ("max_keypoints: ...").
  core::Status Validate() const;
};

}  // namespace longmap::loc
