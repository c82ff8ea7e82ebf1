#include "shared/loc/localizer.h"

namespace longmap::loc {

core::Status LocalizerOptions::Validate() const {
  LONGMAP_RETURN_IF_ERROR(retrieval.Validate());
  LONGMAP_RETURN_IF_ERROR(covisibility.Validate());
  return ransac.Validate();
}

const char* LocalizationStatusName(LocalizationStatus status) {
  switch (status) {
    case LocalizationStatus::kLocalized: return "localized";
    case LocalizationStatus::kNoMatches: return "no_matches";
    case LocalizationStatus::kCovisibilityRejected: return "covisibility_rejected";
    case LocalizationStatus::kPoseRejected: return "pose_rejected";
  }
  return "unknown";
}

core::Expected<Localizer> Localizer::Create(const InvertedMultiIndex* index,
                                            std::span<const Eigen::Vector3d> p_G_landmarks,
                                            const LocalizerOptions& options,
                                            const core::Clock* clock) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  if (index == nullptr || clock == nullptr) {
    return core::InvalidArgument("localizer: index and clock must be given");
  }
  if (p_G_landmarks.size() < index->landmark_bound()) {
    return core::InvalidArgument("localizer: the index refers to landmark " +
                                 std::to_string(index->landmark_bound() - 1) + " but only " +
                                 std::to_string(p_G_landmarks.size()) + " landmark positions were given");
  }
  return Localizer(index, p_G_landmarks, options, clock);
}

LocalizationResult Localizer::Localize(const LocalizationQuery& query) {
  LONGMAP_CHECK(query.bearings_C.size() == query.descriptors.size(),
                "a query needs one bearing per descriptor");
  LocalizationResult result;
  const core::TimeNs t0 = clock_->NowNs();

  matches_.clear();
  index_->Query(query.descriptors, options_.retrieval, &scratch_, &matches_);
  result.num_matches = static_cast<int>(matches_.size());
  const core::TimeNs t1 = clock_->NowNs();
  result.timings.retrieval_ms = core::NsToMilliseconds(t1 - t0);
  if (matches_.empty()) {
    result.timings.total_ms = result.timings.retrieval_ms;
    return result;
  }

  CovisibilityResult covisible = FilterByCovisibility(matches_, options_.covisibility);
  const core::TimeNs t2 = clock_->NowNs();
  result.timings.covisibility_ms = core::NsToMilliseconds(t2 - t1);
  result.num_correspondences = static_cast<int>(covisible.correspondences.size());
  if (!covisible.accepted) {
    result.status = LocalizationStatus::kCovisibilityRejected;
    result.timings.total_ms = core::NsToMilliseconds(t2 - t0);
    return result;
  }

  const auto& corr = covisible.correspondences;
  std::vector<Eigen::Vector3d> bearings(corr.size());
  std::vector<Eigen::Vector3d> points(corr.size());
  std::vector<uint32_t> keypoints(corr.size());
  for (size_t i = 0; i < corr.size(); ++i) {
    LONGMAP_CHECK(corr[i].landmark < p_G_landmarks_.size(), "landmark index outside the database");
    bearings[i] = query.bearings_C[corr[i].query];
    points[i] = p_G_landmarks_[corr[i].landmark];
    keypoints[i] = corr[i].query;
  }
  AbsolutePoseRansacOptions ransac = options_.ransac;
  if (query.focal_length_px > 0.0) ransac.focal_length_px = query.focal_length_px;
  const AbsolutePoseResult pose = EstimateAbsolutePose(bearings, points, keypoints, ransac);
  const core::TimeNs t3 = clock_->NowNs();
  result.timings.pose_ms = core::NsToMilliseconds(t3 - t2);
  result.timings.total_ms = core::NsToMilliseconds(t3 - t0);

  result.pose_outcome = pose.outcome;
  result.T_G_C = pose.T_G_C;
  result.covariance_C = pose.covariance;
  result.inlier_ratio = pose.inlier_ratio;
  for (uint32_t i : pose.inliers) result.inliers.push_back(corr[i]);
  if (query.T_I_C.has_value()) {
    // T_G_I = T_G_C T_C_I and T_G_C Exp(xi) T_C_I = T_G_I Exp(Ad(T_I_C) xi).
    result.T_G_I = pose.T_G_C * query.T_I_C->Inverse();
    const core::Matrix6d adjoint = query.T_I_C->Adjoint();
    result.covariance_I = adjoint * pose.covariance * adjoint.transpose();
  }
  result.status = pose.accepted() ? LocalizationStatus::kLocalized : LocalizationStatus::kPoseRejected;
  return result;
}

void BearingsFromPixels(const sensors::Camera& camera, std::span<const Eigen::Vector2d> pixels,
                        std::vector<Eigen::Vector3d>* bearings_C, std::vector<uint8_t>* valid) {
  bearings_C->resize(pixels.size());
  valid->resize(pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i) {
    Eigen::Vector3d f;
    const bool ok = camera.Unproject(pixels[i], &f);
    (*valid)[i] = ok ? 1 : 0;
    (*bearings_C)[i] = ok ? f.normalized() : Eigen::Vector3d::UnitZ();
  }
}

}  // namespace longmap::loc
