#pragma once

// The localization engine's one entry point (DESIGN.md "Engines"): one camera image in, its
// keypoints (the caller's tracked features, or GridDetector's), BRISK descriptors, unit bearings,
// then Localizer (retrieval, covisibility, P3P RANSAC, refinement) with the camera's extrinsics,
// so the result is T_G_I with its covariance and every stage's time. longmapd's localization
// thread and `longmap localize` call only this, so what is measured offline is what the robot
// runs. No threads and no middleware here: the daemon wraps it in its thread.
//
// The map (swappable while the daemon runs): another thread loads and checks a new map, then
// Install()s it; the swap happens at the start of the next query, so a query never sees a map
// change under it, and a bad map (one that fails to load or to check) never replaces the good one.

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/features/brisk_describer.h"
#include "shared/features/grid_detector.h"
#include "shared/loc/frame_localizer_options.h"
#include "shared/loc/localization_map_handle.h"
#include "shared/loc/localizer.h"
#include "shared/sensors/rig.h"

namespace longmap::loc {

// One image of the localizer's camera and the features the caller tracked in it, if any.
struct FrameQuery {
  cv::Mat image;                                 // CV_8UC1 (a view is fine: it is only read)
  std::span<const cv::Point2f> tracked_px = {};  // empty: none; detected then
  std::span<const int> track_lengths = {};       // one per tracked point: images its track is in
};

struct FrameLocalization {
  bool queried = false;  // false: no map, or fewer than min_keypoints keypoints were usable
  KeypointSource keypoints = KeypointSource::kDetected;  // where this query's keypoints came from
  int num_keypoints = 0;       // with a valid descriptor and bearing
  uint32_t map_generation = 0;
  double detect_ms = 0.0;      // GridDetector (0 with tracked keypoints)
  double describe_ms = 0.0;    // BRISK + bearings
  LocalizationResult result;   // T_G_I, covariance_I, inliers, status, the Localizer's timings
};

// The selection rule for tracked keypoints: indices of the longest tracks first (ties keep the
// given order), at most max_count. Long tracks are the most stable corners, and the ones a map
// built by ingest holds. longmapd's VIO thread applies it too, to fit its message's capacity.
std::vector<uint32_t> LongestTracksFirst(std::span<const int> track_lengths, size_t max_count);

class FrameLocalizer {
 public:
  // The rig gives camera options.camera_index's model and T_I_C. `clock` times the stages (the
  // daemon's monotonic clock, `localize`'s thread CPU clock); null: the monotonic clock.
  static core::Expected<std::unique_ptr<FrameLocalizer>> Create(
      const sensors::Rig& rig, const FrameLocalizerOptions& options, const core::Clock* clock);

  // Any thread. Checks the handle (index present, landmark table long enough, a Localizer can be
  // made over it) and queues it for the next query. Returns the generation it will have.
  core::Expected<uint32_t> Install(LocalizationMapHandle map);
  bool has_map() const;

  // The querying thread only. An image that is empty or not 8-bit grey is an error (the caller's
  // input); every algorithmic outcome is in the FrameLocalization.
  core::Expected<FrameLocalization> Localize(const FrameQuery& frame);
  // The query after description, for tests with synthetic descriptors.
  FrameLocalization LocalizeDescribed(std::span<const Eigen::Vector3d> bearings_C,
                                      std::span<const Descriptor> descriptors);

  const FrameLocalizerOptions& options() const { return options_; }
  const sensors::RigCamera& camera() const { return camera_; }

 private:
  FrameLocalizer(const sensors::RigCamera& camera, const FrameLocalizerOptions& options,
                 const core::Clock* clock)
      : camera_(camera),
        options_(options),
        clock_(clock),
        detector_(options.detector),
        brisk_(options.brisk) {}
  void SwapInPendingMap();

  sensors::RigCamera camera_;
  FrameLocalizerOptions options_;
  const core::Clock* clock_;
  features::GridDetector detector_;
  features::BriskDescriber brisk_;

  mutable std::mutex mutex_;  // guards pending_ and the generations
  std::unique_ptr<LocalizationMapHandle> pending_;
  uint32_t next_generation_ = 1;
  uint32_t pending_generation_ = 0;

  // The querying thread's own.
  LocalizationMapHandle current_;
  uint32_t current_generation_ = 0;
  std::optional<Localizer> localizer_;
  std::vector<cv::KeyPoint> keypoints_;
  std::vector<Eigen::Vector2d> pixels_;
  std::vector<Descriptor> descriptors_;
  std::vector<Eigen::Vector3d> bearings_;
  std::vector<uint8_t> bearing_valid_;
};

}  // namespace longmap::loc
