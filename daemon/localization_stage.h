#pragma once

// The localization thread's work, without the thread: the current map (swappable while the
// daemon runs), a Localizer over it, and the query of one frame: BRISK descriptors of the frame's
// tracked features (the tracker already chose well-spread, trackable corners), their bearings,
// and the query with the camera's extrinsics so the result is T_G_I.
//
// Map reload (SIGHUP): another thread loads and validates the new map, then Install()s it; the
// swap happens at the start of the next query, so a query never sees a map change under it and
// a bad map (one that fails to load) never replaces the good one.

#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "shared/core/status.h"
#include "shared/features/brisk_describer.h"
#include "shared/loc/localizer.h"
#include "shared/sensors/rig.h"

namespace longmap::daemon {

// What a Localizer needs from a map, with the owner that keeps it alive: a loc::LocalizationMap
// in the daemon, a synthetic index in tests.
struct LocalizationMapHandle {
  std::shared_ptr<const void> owner;
  const loc::InvertedMultiIndex* index = nullptr;
  std::span<const Eigen::Vector3d> p_G_landmarks;
  std::string description;  // "map.loc: 12000 landmarks, 180000 observations"
  // EVALUATION ONLY: the map frame in the dataset's ground-truth world, from the keyframes that
  // carry ground truth, so the report can score published map poses without re-aligning them.
  std::optional<core::SE3> T_W_G_ground_truth;
};

struct LocalizationQueryOutcome {
  bool queried = false;      // false: too few describable keypoints, or no map
  int num_keypoints = 0;     // with a valid descriptor and bearing
  double describe_ms = 0.0;  // BRISK + bearings
  uint32_t map_generation = 0;
  loc::LocalizationResult result;
};

class LocalizationStage {
 public:
  struct Options {
    loc::LocalizerOptions localizer;
    features::BriskDescriberOptions brisk;
    int camera_index = 0;
    int min_keypoints = 30;
  };

  // The rig gives the query camera's model and T_I_C.
  static core::Expected<std::unique_ptr<LocalizationStage>> Create(const sensors::Rig& rig,
                                                                   const Options& options,
                                                                   const core::Clock* clock);

  // Any thread. Checks the handle (index present, landmark table long enough) and queues it for
  // the next query. Returns the generation it will have.
  core::Expected<uint32_t> Install(LocalizationMapHandle map);
  bool has_map() const;

  // Localization thread only.
  LocalizationQueryOutcome QueryImage(const cv::Mat& image, std::span<const cv::Point2f> points);
  // The query after description, for tests with synthetic descriptors.
  LocalizationQueryOutcome QueryDescriptors(std::span<const Eigen::Vector3d> bearings_C,
                                            std::span<const loc::Descriptor> descriptors);

 private:
  LocalizationStage(const sensors::RigCamera& camera, const Options& options,
                    const core::Clock* clock)
      : camera_(camera), options_(options), clock_(clock), brisk_(options.brisk) {}
  void SwapInPendingMap();

  sensors::RigCamera camera_;
  Options options_;
  const core::Clock* clock_;
  features::BriskDescriber brisk_;

  mutable std::mutex mutex_;  // guards pending_ and generations
  std::unique_ptr<LocalizationMapHandle> pending_;
  uint32_t next_generation_ = 1;
  uint32_t pending_generation_ = 0;

  // Localization thread's own.
  LocalizationMapHandle current_;
  uint32_t current_generation_ = 0;
  std::optional<loc::Localizer> localizer_;
  std::vector<Eigen::Vector3d> bearings_;
  std::vector<loc::Descriptor> descriptors_;
};

}  // namespace longmap::daemon
