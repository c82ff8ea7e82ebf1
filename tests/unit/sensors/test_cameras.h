#pragma once

// Realistic calibrations shared by the sensors tests, and the whole-image checks every model must
// pass.

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include "shared/sensors/camera.h"

namespace longmap::sensors::testing {

// EuRoC MAV cam0 (mav0/cam0/sensor.yaml).
inline constexpr double kEurocK1 = -0.28340811;
inline constexpr double kEurocK2 = 0.07395907;
inline constexpr double kEurocP1 = 0.00019359;
inline constexpr double kEurocP2 = 1.76187114e-05;
inline Camera EurocCam0() {
  return Camera::Create(
             CameraModelType::kPinholeRadtan, 752, 480,
             {458.654, 457.296, 367.215, 248.375, kEurocK1, kEurocK2, kEurocP1, kEurocP2})
      .value();
}

// A Kalibr-style equidistant fisheye on a 512x512 TUM-VI-like sensor; its corners are ~106 deg
// off the optical axis, so the model is exercised beyond 90 deg.
inline Camera TumViLikeFisheye() {
  return Camera::Create(CameraModelType::kPinholeEquidistant, 512, 512,
                        {190.97, 190.97, 254.93, 256.90, -0.00228, 0.00384, -0.00415, 0.00138})
      .value();
}

// An Intel ZR300 fisheye camera with the FOV model.
inline Camera Zr300Fisheye() {
  return Camera::Create(CameraModelType::kFov, 640, 480, {255.9, 256.0, 315.7, 241.2, 0.925})
      .value();
}

// The pixels of a grid every `step_px` over the whole image, with the last row and column (so
// all four corners) and the principal point included.
inline std::vector<Eigen::Vector2d> ImageGrid(const Camera& camera, int step_px) {
  std::vector<int> us;
  std::vector<int> vs;
  for (int u = 0; u < camera.width(); u += step_px) us.push_back(u);
  if (us.back() != camera.width() - 1) us.push_back(camera.width() - 1);
  for (int v = 0; v < camera.height(); v += step_px) vs.push_back(v);
  if (vs.back() != camera.height() - 1) vs.push_back(camera.height() - 1);
  std::vector<Eigen::Vector2d> grid;
  for (const int v : vs) {
    for (const int u : us) grid.emplace_back(u, v);
  }
  grid.emplace_back(camera.cx(), camera.cy());
  return grid;
}

// Project(Unproject(uv)) == uv to `tolerance_px` at every grid pixel, and every bearing is unit.
inline ::testing::AssertionResult RoundTripsOnGrid(const Camera& camera, int step_px,
                                                   double tolerance_px) {
  double max_error_px = 0.0;
  for (const Eigen::Vector2d& uv : ImageGrid(camera, step_px)) {
    Eigen::Vector3d bearing;
    if (!camera.Unproject(uv, &bearing)) {
      return ::testing::AssertionFailure() << "Unproject failed at (" << uv.transpose() << ")";
    }
    if (std::abs(bearing.norm() - 1.0) > 1e-12) {
      return ::testing::AssertionFailure() << "bearing not unit at (" << uv.transpose() << ")";
    }
    Eigen::Vector2d uv2;
    if (!camera.Project(bearing, &uv2)) {
      return ::testing::AssertionFailure()
             << "Project failed at the bearing of (" << uv.transpose() << ")";
    }
    max_error_px = std::max(max_error_px, (uv2 - uv).norm());
    if (!((uv2 - uv).norm() <= tolerance_px)) {
      return ::testing::AssertionFailure()
             << "round trip of (" << uv.transpose() << ") gave (" << uv2.transpose() << ")";
    }
  }
  return ::testing::AssertionSuccess() << "max error " << max_error_px << " px";
}

}  // namespace longmap::sensors::testing
