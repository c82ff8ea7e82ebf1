#include "shared/features/feature_prediction.h"

#include <limits>

#include "shared/core/check.h"

namespace longmap::features {
namespace {

// Projects p_C1 into camera1; falls back to `fallback` when it cannot or lands outside the image.
bool ProjectOrKeep(const sensors::Camera& camera1, const Eigen::Vector3d& p_C1,
                   const cv::Point2f& fallback, cv::Point2f* out) {
  Eigen::Vector2d uv;
  if (p_C1.allFinite() && camera1.Project(p_C1, &uv) && camera1.IsInImage(uv)) {
    *out = cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
    return true;
  }
  *out = fallback;
  return false;
}

}  // namespace

void UnprojectPoints(const sensors::Camera& camera, const std::vector<cv::Point2f>& points,
                     std::vector<Eigen::Vector3d>* bearings, std::vector<uint8_t>* ok) {
  bearings->resize(points.size());
  ok->resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const bool good = camera.Unproject(Eigen::Vector2d(points[i].x, points[i].y), &(*bearings)[i]);
    (*ok)[i] = good ? 1 : 0;
    if (!good) (*bearings)[i].setConstant(std::numeric_limits<double>::quiet_NaN());
  }
}

int PredictWithRotation(const sensors::Camera& camera, const Eigen::Matrix3d& R_C1_C0,
                        const std::vector<cv::Point2f>& points,
                        const std::vector<Eigen::Vector3d>& bearings_C0,
                        std::vector<cv::Point2f>* predicted) {
  LONGMAP_CHECK(points.size() == bearings_C0.size(), "one bearing per point");
  predicted->resize(points.size());
  int num_fallback = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!ProjectOrKeep(camera, R_C1_C0 * bearings_C0[i], points[i], &(*predicted)[i])) {
      ++num_fallback;
    }
  }
  return num_fallback;
}

int PredictAtDepth(const sensors::Camera& camera1, const core::SE3& T_C1_C0, double depth_m,
                   const std::vector<cv::Point2f>& points,
                   const std::vector<Eigen::Vector3d>& bearings_C0,
                   std::vector<cv::Point2f>* predicted) {
  LONGMAP_CHECK(points.size() == bearings_C0.size(), "one bearing per point");
  predicted->resize(points.size());
  const Eigen::Matrix3d R = T_C1_C0.R();
  int num_fallback = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p_C1 = R * (depth_m * bearings_C0[i]) + T_C1_C0.t();
    if (!ProjectOrKeep(camera1, p_C1, points[i], &(*predicted)[i])) ++num_fallback;
  }
  return num_fallback;
}

}  // namespace longmap::features
