#pragma once

// One query frame against the localization database: retrieval (inverted_multi_index.h) ->
// covisibility filter (covisibility_filter.h) -> P3P RANSAC + refinement (absolute_pose_ransac.h).
// The result is an algorithmic outcome (STYLE.md tier 3): localized, or rejected with the stage
// that rejected it, plus the per-stage timings the daemon logs.
//
// A Localizer holds scratch buffers, so one instance serves one thread; the index and landmark
// positions it points to are shared read-only and must outlive it.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/loc/absolute_pose_ransac.h"
#include "shared/loc/covisibility_filter.h"
#include "shared/loc/inverted_multi_index.h"
#include "shared/sensors/camera.h"

namespace longmap::loc {

struct LocalizerOptions {
  MultiIndexQueryOptions retrieval;
  CovisibilityOptions covisibility;
  AbsolutePoseRansacOptions ransac;  // focal_length_px is overwritten by each query's
  core::Status Validate() const;
};

// One camera image's keypoints: unit bearings in the camera frame and their descriptors.
struct LocalizationQuery {
  std::span<const Eigen::Vector3d> bearings_C;
  std::span<const Descriptor> descriptors;
  double focal_length_px = 0.0;  // mean focal length, turns the pixel threshold into an angle
  std::optional<core::SE3> T_I_C;  // camera in the body frame; fills T_G_I when given
};

enum class LocalizationStatus {
  kLocalized,
  kNoMatches,             // retrieval found nothing
  kCovisibilityRejected,  // the largest covisibility component was too small
  kPoseRejected,          // RANSAC found no pose with enough inliers (see pose_outcome)
};
const char* LocalizationStatusName(LocalizationStatus status);

struct LocalizationTimings {
  double retrieval_ms = 0.0;
  double covisibility_ms = 0.0;
  double pose_ms = 0.0;    // RANSAC and refinement
  double total_ms = 0.0;
};

struct LocalizationResult {
  LocalizationStatus status = LocalizationStatus::kNoMatches;
  PoseOutcome pose_outcome = PoseOutcome::kTooFewCorrespondences;
  core::SE3 T_G_C;
  std::optional<core::SE3> T_G_I;
  // Of xi in T_G_C * Exp(xi) (and of T_G_I * Exp(xi) for covariance_I), [rho (m); phi (rad)].
  core::Matrix6d covariance_C = core::Matrix6d::Zero();
  std::optional<core::Matrix6d> covariance_I;
  std::vector<Correspondence> inliers;  // (query keypoint, landmark), one per inlier keypoint
  int num_matches = 0;           // retrieved neighbours
  int num_correspondences = 0;   // after the covisibility filter
  double inlier_ratio = 0.0;
  LocalizationTimings timings;
  bool localized() const { return status == LocalizationStatus::kLocalized; }
};

class Localizer {
 public:
  static core::Expected<Localizer> Create(const InvertedMultiIndex* index,
                                          std::span<const Eigen::Vector3d> p_G_landmarks,
                                          const LocalizerOptions& options,
                                          const core::Clock* clock = &core::MonotonicClock::Instance());

  // Query inputs must have equal sizes (checked: a mismatch is a caller bug).
  LocalizationResult Localize(const LocalizationQuery& query);

  const LocalizerOptions& options() const { return options_; }

 private:
  Localizer(const InvertedMultiIndex* index, std::span<const Eigen::Vector3d> p_G_landmarks,
            const LocalizerOptions& options, const core::Clock* clock)
      : index_(index), p_G_landmarks_(p_G_landmarks), options_(options), clock_(clock) {}

  const InvertedMultiIndex* index_;
  std::span<const Eigen::Vector3d> p_G_landmarks_;
  LocalizerOptions options_;
  const core::Clock* clock_;
  MultiIndexScratch scratch_;
  std::vector<IndexMatch> matches_;
};

// Unit bearings of pixels through any camera model; false entries in *valid where the model
// cannot invert the pixel (their bearing is set to +z and must not be used).
void BearingsFromPixels(const sensors::Camera& camera, std::span<const Eigen::Vector2d> pixels,
                        std::vector<Eigen::Vector3d>* bearings_C, std::vector<uint8_t>* valid);

}  // namespace longmap::loc
