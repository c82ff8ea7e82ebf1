#include "shared/features/feature_tracker.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "shared/features/feature_prediction.h"
#include "shared/core/text.h"
#include "shared/features/neighbor_grid.h"

namespace longmap::features {

core::Status FeatureTrackerOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(detector.Validate());
  LONGMAP_RETURN_IF_ERROR(pyramid.Validate().WithContext("FeatureTrackerOptions.pyramid"));
  LONGMAP_RETURN_IF_ERROR(klt.Validate().WithContext("FeatureTrackerOptions.klt"));
  if (klt.window_size_px > pyramid.window_size_px || klt.max_level > pyramid.max_level) {
    return core::InvalidArgument(
        "FeatureTrackerOptions: klt (window " + std::to_string(klt.window_size_px) + " px, " +
        std::to_string(klt.max_level) + " levels) needs more than pyramid (window " +
        std::to_string(pyramid.window_size_px) + " px, " + std::to_string(pyramid.max_level) +
        " levels)");
  }
  LONGMAP_RETURN_IF_ERROR(ransac.Validate().WithContext("FeatureTrackerOptions.ransac"));
  if (!(min_track_distance_px >= 0.0 && min_track_distance_px < 1e3)) {
    return core::InvalidArgument(
        "FeatureTrackerOptions.min_track_distance_px: expected in [0, 1000) px, got " +
        core::FormatDouble(min_track_distance_px));
  }
  return core::Status::Ok();
}

core::Expected<FeatureTracker> FeatureTracker::Create(const sensors::Camera& camera,
                                                      const FeatureTrackerOptions& options,
                                                      TrackIdGenerator* track_ids) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LONGMAP_CHECK(track_ids != nullptr, "FeatureTracker needs the session's TrackIdGenerator");
  return FeatureTracker(camera, options, track_ids);
}

void FeatureTracker::Reset() {
  features_ = FrameFeatures();
  pyramid_ = ImagePyramid();
}

core::Status FeatureTracker::ContinueTracks(const ImagePyramid& pyramid,
                                            const Eigen::Matrix3d* R_Ccur_Cprev,
                                            FrameFeatures* next, TrackingStats* stats) const {
  const FrameFeatures& prev = features_;
  std::vector<cv::Point2f> guess;
  if (R_Ccur_Cprev != nullptr) {
    stats->num_prediction_fallbacks =
        PredictWithRotation(camera_, *R_Ccur_Cprev, prev.points_px, prev.bearings, &guess);
  }
  LONGMAP_ASSIGN_OR_RETURN(const KltResult klt,
                           TrackKlt(pyramid_, pyramid, prev.points_px,
                                    R_Ccur_Cprev != nullptr ? &guess : nullptr, options_.klt));
  stats->num_klt_lost = klt.num_lost + klt.num_out_of_image;
  stats->num_forward_backward = klt.num_forward_backward;

  // Survivors of KLT, with their bearing in both images.
  std::vector<int> from;  // index into prev
  std::vector<cv::Point2f> points;
  std::vector<Eigen::Vector3d> bearings_prev, bearings_cur;
  for (size_t i = 0; i < prev.size(); ++i) {
    if (!klt.tracked(i)) continue;
    Eigen::Vector3d f;
    if (!camera_.Unproject(Eigen::Vector2d(klt.points[i].x, klt.points[i].y), &f)) {
      ++stats->num_klt_lost;
      continue;
    }
    from.push_back(static_cast<int>(i));
    points.push_back(klt.points[i]);
    bearings_prev.push_back(prev.bearings[i]);
    bearings_cur.push_back(f);
  }

  std::vector<uint8_t> keep(from.size(), 1);
  if (options_.reject_outliers && !from.empty()) {
    RelativePoseRansacResult ransac;
    if (R_Ccur_Cprev != nullptr) {
      stats->rejection = OutlierRejection::kTwoPoint;
      ransac = TwoPointRansac(bearings_prev, bearings_cur, *R_Ccur_Cprev, camera_.MeanFocalLength(),
                              options_.ransac);
    } else {
      stats->rejection = OutlierRejection::kFivePoint;
      LONGMAP_ASSIGN_OR_RETURN(ransac, FivePointRansac(bearings_prev, bearings_cur,
                                                       camera_.MeanFocalLength(), options_.ransac));
    }
    stats->ransac_estimated = ransac.estimated;
    keep = std::move(ransac.inliers);
    stats->num_ransac_rejected =
        static_cast<int>(from.size()) - static_cast<int>(std::count(keep.begin(), keep.end(), 1));
  }

  // Oldest tracks claim their spot first.
  std::vector<int> order(from.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return prev.track_lengths[from[a]] > prev.track_lengths[from[b]];
  });
  NeighborGrid taken(camera_.width(), camera_.height(), options_.min_track_distance_px);
  for (int k : order) {
    if (!keep[k]) continue;
    if (taken.HasNeighbor(points[k])) {
      keep[k] = 0;
      ++stats->num_merged;
      continue;
    }
    taken.Insert(points[k]);
  }
  for (size_t k = 0; k < from.size(); ++k) {  // in the previous image's order
    if (!keep[k]) continue;
    next->track_ids.push_back(prev.track_ids[from[k]]);
    next->points_px.push_back(points[k]);
    next->bearings.push_back(bearings_cur[k]);
    next->track_lengths.push_back(prev.track_lengths[from[k]] + 1);
  }
  stats->num_tracked = static_cast<int>(next->size());
  return core::Status::Ok();
}

core::Expected<TrackingStats> FeatureTracker::Process(const cv::Mat& image,
                                                      const Eigen::Matrix3d* R_Ccur_Cprev) {
  if (image.cols != camera_.width() || image.rows != camera_.height()) {
    return core::InvalidArgument("FeatureTracker::Process: image is " + std::to_string(image.cols) +
                                 "x" + std::to_string(image.rows) + ", the camera " +
                                 std::to_string(camera_.width()) + "x" +
                                 std::to_string(camera_.height()));
  }
  LONGMAP_ASSIGN_OR_RETURN(ImagePyramid pyramid, ImagePyramid::Build(image, options_.pyramid));
  TrackingStats stats;
  stats.num_previous = static_cast<int>(features_.size());
  FrameFeatures next;
  if (!pyramid_.empty() && features_.size() > 0) {
    LONGMAP_RETURN_IF_ERROR(ContinueTracks(pyramid, R_Ccur_Cprev, &next, &stats));
  }

  LONGMAP_ASSIGN_OR_RETURN(const std::vector<cv::KeyPoint> corners,
                           detector_.Detect(pyramid.image(), next.points_px));
  for (const cv::KeyPoint& k : corners) {
    Eigen::Vector3d f;
    if (!camera_.Unproject(Eigen::Vector2d(k.pt.x, k.pt.y), &f)) continue;
    next.track_ids.push_back(track_ids_->Next());
    next.points_px.push_back(k.pt);
    next.bearings.push_back(f);
    next.track_lengths.push_back(1);
    ++stats.num_new;
  }
  features_ = std::move(next);
  pyramid_ = std::move(pyramid);
  return stats;
}

}  // namespace longmap::features
