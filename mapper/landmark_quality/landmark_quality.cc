#include "mapper/landmark_quality/landmark_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace longmap::landmark_quality {

core::Status LandmarkQualityOptions::Validate() const {
  if (min_observers < 1) {
    return core::InvalidArgument("min_observers: expected >= 1, got " + std::to_string(min_observers));
  }
  if (!(min_observation_angle_deg >= 0.0 && min_observation_angle_deg <= 180.0)) {
    return core::InvalidArgument("min_observation_angle_deg: expected in [0, 180], got " +
                                 std::to_string(min_observation_angle_deg));
  }
  if (!std::isfinite(min_distance_m) || !std::isfinite(max_distance_m) || !(min_distance_m < max_distance_m)) {
    return core::InvalidArgument("min_distance_m / max_distance_m: expected finite with min < max, got " +
                                 std::to_string(min_distance_m) + " / " + std::to_string(max_distance_m));
  }
  return core::Status::Ok();
}

map::LandmarkQuality EvaluateLandmarkQuality(const map::Map& map, const map::Landmark& landmark,
                                             const LandmarkQualityOptions& options) {
  if (static_cast<int>(landmark.observations.size()) < options.min_observers) {
    return map::LandmarkQuality::kBad;
  }
  const Eigen::Vector3d p_G = map.LandmarkPositionInGlobal(landmark.id);
  std::vector<Eigen::Vector3d> rays;
  rays.reserve(landmark.observations.size());
  double closest_signed_m = std::numeric_limits<double>::infinity();
  for (const map::Observation& o : landmark.observations) {
    const core::SE3 T_G_C = map.T_G_C(o.vertex_id, o.camera_index);
    const Eigen::Vector3d ray = T_G_C.t() - p_G;
    const double distance = ray.norm();
    const double z_C = (T_G_C.Inverse() * p_G).z();
    closest_signed_m = std::min(closest_signed_m, z_C < 0.0 ? -distance : distance);
    if (distance > 0.0) rays.push_back(ray / distance);
  }
  if (closest_signed_m < options.min_distance_m || closest_signed_m > options.max_distance_m) {
    return map::LandmarkQuality::kBad;
  }
  // Largest pairwise angle = smallest pairwise cosine; O(n^2) over a landmark's observers.
  double min_cos = 1.0;
  for (size_t i = 0; i < rays.size(); ++i) {
    for (size_t j = i + 1; j < rays.size(); ++j) min_cos = std::min(min_cos, rays[i].dot(rays[j]));
  }
  const double max_angle_rad = std::acos(std::clamp(min_cos, -1.0, 1.0));
  if (max_angle_rad < options.min_observation_angle_deg * M_PI / 180.0) return map::LandmarkQuality::kBad;
  return map::LandmarkQuality::kGood;
}

core::Expected<LandmarkQualityResult> UpdateLandmarkQuality(map::Map* map,
                                                            const LandmarkQualityOptions& options,
                                                            bool remove_bad,
                                                            core::ProgressReporter* progress) {
  LONGMAP_RETURN_IF_ERROR(options.Validate());
  LandmarkQualityResult result;
  std::vector<map::LandmarkId> bad;
  for (const auto& [id, landmark] : map->landmarks()) {
    const map::LandmarkQuality quality = EvaluateLandmarkQuality(*map, landmark, options);
    if (quality == map::LandmarkQuality::kGood) {
      ++result.good;
    } else {
      ++result.bad;
      bad.push_back(id);
    }
    map->MutableLandmark(id).quality = quality;
    if (progress != nullptr) progress->Add();
  }
  if (remove_bad) {
    for (const map::LandmarkId& id : bad) LONGMAP_RETURN_IF_ERROR(map->RemoveLandmark(id));
    result.removed = static_cast<int64_t>(bad.size());
  }
  return result;
}

}  // namespace longmap::landmark_quality
