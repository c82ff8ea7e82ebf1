#pragma once

// Where a feature should appear in another view, used to seed KLT:
//  - after a known rotation (IMU gyro integration between frames): a point at infinity moves as
//      uv1 = Project(R_C1_C0 * f0),  f0 = Unproject(uv0)
//    which is exact for pure rotation and, for translation t, off by the parallax ~ f |t| / depth;
//  - in a second camera at an assumed depth d (stereo):
//      uv1 = Project(R_C1_C0 * d f0 + t_C1_C0).
// Both go through the camera models, so they work for fisheye lenses. Where a model cannot
// project the prediction or it leaves the image, the original pixel is used instead.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

#include "shared/core/se3.h"
#include "shared/sensors/camera.h"

namespace longmap::features {

// Unit bearings of pixels; ok[i] = 0 where the model cannot unproject (bearing set to NaN).
void UnprojectPoints(const sensors::Camera& camera, const std::vector<cv::Point2f>& points,
                     std::vector<Eigen::Vector3d>* bearings, std::vector<uint8_t>* ok);

// Predictions for features at `points` (px in camera) with bearings `bearings_C0` after the
// rotation R_C1_C0. Returns the number of features that fell back to their old position.
int PredictWithRotation(const sensors::Camera& camera, const Eigen::Matrix3d& R_C1_C0,
                        const std::vector<cv::Point2f>& points,
                        const std::vector<Eigen::Vector3d>& bearings_C0,
                        std::vector<cv::Point2f>* predicted);

// Predictions in camera1 of features with bearings `bearings_C0` in camera0 at depth_m along the
// ray (distance from camera0's centre), with T_C1_C0 the rig extrinsics.
int PredictAtDepth(const sensors::Camera& camera1, const core::SE3& T_C1_C0, double depth_m,
                   const std::vector<cv::Point2f>& points,
                   const std::vector<Eigen::Vector3d>& bearings_C0,
                   std::vector<cv::Point2f>* predicted);

}  // namespace longmap::features
