#pragma once

// What the camera models' OpenCV comparisons share: seeded points in front of the camera, the
// model's intrinsics as OpenCV's K, and the point-by-point check against OpenCV's pixels.

#include <cstdint>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "shared/sensors/camera.h"

namespace longmap::sensors::testing {

// n points (a z, b z, z): a, b uniform in [-max_tan, max_tan] (tangents of the angle off the
// axis), z uniform in [0.3, 30] m, from a generator seeded with `seed`.
inline std::vector<cv::Point3d> RandomPointsInFront(uint32_t seed, double max_tan, int n = 500) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> lateral(-max_tan, max_tan);
  std::uniform_real_distribution<double> depth(0.3, 30.0);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < n; ++i) {
    const double z = depth(rng);
    points.emplace_back(lateral(rng) * z, lateral(rng) * z, z);
  }
  return points;
}

inline cv::Matx33d OpenCvCameraMatrix(const Camera& camera) {
  return {camera.fx(), 0, camera.cx(), 0, camera.fy(), camera.cy(), 0, 0, 1};
}

// camera.Project of every object point lands within 1e-9 px of OpenCV's image point.
inline void ExpectProjectsAsOpenCv(const Camera& camera,
                                   const std::vector<cv::Point3d>& object_points,
                                   const std::vector<cv::Point2d>& image_points) {
  ASSERT_EQ(image_points.size(), object_points.size());
  for (size_t i = 0; i < object_points.size(); ++i) {
    const cv::Point3d& p = object_points[i];
    Eigen::Vector2d uv;
    ASSERT_TRUE(camera.Project({p.x, p.y, p.z}, &uv));
    EXPECT_NEAR(uv.x(), image_points[i].x, 1e-9) << i;
    EXPECT_NEAR(uv.y(), image_points[i].y, 1e-9) << i;
  }
}

}  // namespace longmap::sensors::testing
