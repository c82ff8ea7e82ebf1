#pragma once

// The per-camera front end of the VIO: given each new image (and, when the IMU has it, the
// rotation since the previous image), it keeps a set of feature tracks alive:
//   1. KLT from the previous image, seeded by the IMU-predicted rotation (feature_prediction.h),
//      with the forward-backward check (klt_tracker.h);
//   2. outlier rejection on the epipolar constraint of the bearings: 2-point RANSAC with the
//      known rotation, or 5-point RANSAC without it (relative_pose_ransac.h);
//   3. of two tracks that converged onto the same spot, the younger is dropped (they would
//      become two landmarks for one point);
//   4. new corners fill the budget where the surviving tracks are not (grid_detector.h), each
//      a new track with an id from the session's TrackIdGenerator.
// Descriptors are not computed here (BriskDescriber, for keyframes only); stereo matching takes
// this tracker's pyramid and features (StereoMatcher).
//
// A synchronous, single-threaded object, like the VIO core that owns it.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "shared/core/status.h"
#include "shared/features/grid_detector.h"
#include "shared/features/image_pyramid.h"
#include "shared/features/klt_tracker.h"
#include "shared/features/relative_pose_ransac.h"
#include "shared/features/track_id.h"
#include "shared/sensors/camera.h"

namespace longmap::features {

struct FeatureTrackerOptions {
  GridDetectorOptions detector;
  ImagePyramidOptions pyramid;  // built once per image; also serves stereo matching, so
                                // it may be deeper or wider than `klt` needs
  KltOptions klt;
  RelativePoseRansacOptions ransac;
  bool reject_outliers = true;         // run the RANSAC of step 2
  double min_track_distance_px = 2.0;  // two tracks closer than this: the younger goes (px);
                                       // 0 keeps both

  core::Status Validate() const;
};

// The tracked features of the latest image, structure-of-arrays (what OpenCV takes).
struct FrameFeatures {
  std::vector<TrackId> track_ids;
  std::vector<cv::Point2f> points_px;
  std::vector<Eigen::Vector3d> bearings;  // unit, camera frame
  std::vector<int> track_lengths;         // images this track is in, this one included (>= 1)

  size_t size() const { return track_ids.size(); }
};

enum class OutlierRejection : uint8_t { kNone, kTwoPoint, kFivePoint };

struct TrackingStats {
  int num_previous = 0;          // features of the previous image
  int num_klt_lost = 0;          // lost or left the image
  int num_forward_backward = 0;  // failed the round trip
  int num_ransac_rejected = 0;
  int num_merged = 0;                // dropped by min_track_distance_px
  int num_tracked = 0;               // tracks continued into this image
  int num_new = 0;                   // tracks started in this image
  int num_prediction_fallbacks = 0;  // rotation predictions that could not be projected
  OutlierRejection rejection = OutlierRejection::kNone;
  bool ransac_estimated = false;
};

class FeatureTracker {
 public:
  // `track_ids` is the session's generator: shared by the trackers of all cameras of the rig,
  // owned by the caller, and must outlive the tracker.
  static core::Expected<FeatureTracker> Create(const sensors::Camera& camera,
                                               const FeatureTrackerOptions& options,
                                               TrackIdGenerator* track_ids);

  // Processes the next image (CV_8UC1, the camera's size). R_Ccur_Cprev, when given, is the
  // rotation from the previous image's camera frame to this one's (p_Ccur = R * p_Cprev, e.g.
  // R_C_I * R_Icur_Iprev * R_I_C from the gyro), used to seed KLT and for the 2-point RANSAC.
  core::Expected<TrackingStats> Process(const cv::Mat& image,
                                        const Eigen::Matrix3d* R_Ccur_Cprev = nullptr);

  // Drops every track (after tracking loss); the next image only detects.
  void Reset();

  const FrameFeatures& features() const { return features_; }
  // The latest image's pyramid, for stereo matching against the other camera.
  const ImagePyramid& pyramid() const { return pyramid_; }
  const sensors::Camera& camera() const { return camera_; }
  const FeatureTrackerOptions& options() const { return options_; }

 private:
  FeatureTracker(const sensors::Camera& camera, const FeatureTrackerOptions& options,
                 TrackIdGenerator* track_ids)
      : camera_(camera), options_(options), detector_(options.detector), track_ids_(track_ids) {}

  // Steps 1-3: the previous tracks that continue into `pyramid`.
  core::Status ContinueTracks(const ImagePyramid& pyramid, const Eigen::Matrix3d* R_Ccur_Cprev,
                              FrameFeatures* next, TrackingStats* stats) const;

  sensors::Camera camera_;
  FeatureTrackerOptions options_;
  GridDetector detector_;
  TrackIdGenerator* track_ids_;
  ImagePyramid pyramid_;
  FrameFeatures features_;
};

}  // namespace longmap::features
