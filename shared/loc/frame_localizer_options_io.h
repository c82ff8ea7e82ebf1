#pragma once

// The one yaml reader of the localization engine's options (frame_localizer_options.h). Keys are
// the struct's field names; the Localizer's groups sit beside the frame's own keys:
//
//   localizer:
//     camera_index: 0
//     keypoints: tracked        # tracked | detected
//     max_keypoints: 500
//     min_keypoints: 30
//     detector: {max_features: 700, grid_cols: 4, ...}      # features::GridDetectorOptions
//     brisk: {pattern_scale: 1.0, keypoint_size_px: 7.0}    # features::BriskDescriberOptions
//     retrieval: {num_neighbors: -1, ranking: hamming, ...} # MultiIndexQueryOptions
//     covisibility: {keyframe_fraction: 0.25, ...}         # CovisibilityOptions
//     ransac: {pixel_sigma: 2.0, min_inliers: 10, ...}     # AbsolutePoseRansacOptions
//
// config/daemon.yaml documents every key with its unit and default. longmapd reads the section
// inside its own file (daemon_options.cc); `longmap localize --config FILE` reads the same
// section of any file with LoadFrameLocalizerOptions, so it runs a robot's tuning as it is.

#include <string>

#include "shared/core/status.h"
#include "shared/core/yaml_options.h"
#include "shared/loc/frame_localizer_options.h"

namespace longmap::loc {

// Reads the keys of `reader`'s map (the `localizer:` node) into *options, leaving absent keys
// at their values. Wrong types, unknown keys and unknown enum names are recorded in the reader:
// the caller's Finish() reports them as file:line: key 'localizer.x', then Validate() checks.
void ReadFrameLocalizerOptions(core::YamlOptionsReader* reader, FrameLocalizerOptions* options);

// The `localizer:` section of a yaml file, over the defaults, validated. The file's other
// top-level sections (a daemon config's `fusion:`, `queues:`, ...) are not read: they belong to
// other readers. A file without the section is an error: a misnamed file must not run defaults.
core::Expected<FrameLocalizerOptions> LoadFrameLocalizerOptions(const std::string& path);

}  // namespace longmap::loc
