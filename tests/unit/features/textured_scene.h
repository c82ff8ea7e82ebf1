#pragma once

// Synthetic images with exactly known motion for the feature tests and the benchmark: a textured
// plane z_W = depth_m rendered through any camera model from any pose, and the true pixel
// correspondence between two views of it (pixel -> ray -> plane -> other camera).
//
// The texture is band-limited (blurred shapes over multi-scale noise) and sampled bilinearly, so
// the rendered image is a smooth function of the pose: the true correspondence of a pixel is
// exact up to the 8-bit quantization of the rendering (< 0.5 grey levels).

#include <cstdint>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "shared/core/se3.h"
#include "shared/sensors/camera.h"

namespace longmap::features::testing {

// A rich grey texture, CV_8UC1 width x height, deterministic for a seed: random filled polygons
// and ellipses (corners and edges for FAST, KLT and BRISK) over smooth noise, blurred by
// blur_sigma_px.
cv::Mat MakeTexture(int width, int height, uint64_t seed, double blur_sigma_px = 1.0);

struct TexturedPlane {
  cv::Mat texture;            // CV_8UC1; texel (i, j) centred at plane point ((i - w/2) / s, ...)
  double depth_m = 2.0;       // the plane is z_W = depth_m
  double texels_per_m = 150;  // s
};

// What a camera at pose T_W_C sees: CV_8UC1 of the camera's size; rays that miss the plane (or
// the model cannot unproject) are black, the texture repeats by reflection beyond its edges.
cv::Mat RenderPlane(const TexturedPlane& plane, const sensors::Camera& camera,
                    const core::SE3& T_W_C);

// The plane point seen at pixel uv of camera a at T_W_Ca, projected into camera b at T_W_Cb.
// False when the ray misses the plane or b cannot project it.
bool TransferPixel(const TexturedPlane& plane, const sensors::Camera& camera_a,
                   const core::SE3& T_W_Ca, const Eigen::Vector2d& uv_a,
                   const sensors::Camera& camera_b, const core::SE3& T_W_Cb, Eigen::Vector2d* uv_b);

// A pinhole camera without distortion (fx = fy = focal_px, principal point at the centre).
sensors::Camera PinholeCamera(int width, int height, double focal_px);
// An equidistant fisheye with mild distortion (fx = fy = focal_px).
sensors::Camera FisheyeCamera(int width, int height, double focal_px);

}  // namespace longmap::features::testing
