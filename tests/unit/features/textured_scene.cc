#include "tests/unit/features/textured_scene.h"

#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "shared/core/check.h"

namespace longmap::features::testing {
namespace {

// The point of the plane z_W = depth on the ray of pixel uv; false if it misses.
bool PlanePoint(const TexturedPlane& plane, const sensors::Camera& camera, const core::SE3& T_W_C,
                const Eigen::Vector2d& uv, Eigen::Vector3d* p_W) {
  Eigen::Vector3d f_C;
  if (!camera.Unproject(uv, &f_C)) return false;
  const Eigen::Vector3d dir_W = T_W_C.q() * f_C;
  const Eigen::Vector3d& o_W = T_W_C.t();
  if (std::abs(dir_W.z()) < 1e-9) return false;
  const double lambda = (plane.depth_m - o_W.z()) / dir_W.z();
  if (lambda <= 0.0) return false;
  *p_W = o_W + lambda * dir_W;
  return true;
}

}  // namespace

cv::Mat MakeTexture(int width, int height, uint64_t seed, double blur_sigma_px) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Smooth noise at two scales, so that flat-looking areas still have gradients for KLT.
  cv::Mat image(height, width, CV_32F, cv::Scalar(0));
  for (const int cell : {32, 8}) {
    cv::Mat coarse(height / cell + 2, width / cell + 2, CV_32F);
    for (int r = 0; r < coarse.rows; ++r) {
      for (int c = 0; c < coarse.cols; ++c) coarse.at<float>(r, c) = static_cast<float>(unit(rng));
    }
    cv::Mat up;
    cv::resize(coarse, up, cv::Size(coarse.cols * cell, coarse.rows * cell), 0, 0, cv::INTER_CUBIC);
    image += (cell == 32 ? 90.0f : 40.0f) * up(cv::Rect(0, 0, width, height));
  }
  // Shapes: corners and edges at random grey levels.
  const int num_shapes = width * height / 300;
  for (int s = 0; s < num_shapes; ++s) {
    const cv::Point2f centre(static_cast<float>(unit(rng) * width),
                             static_cast<float>(unit(rng) * height));
    const float size = static_cast<float>(3.0 + 14.0 * unit(rng));
    const double grey = 255.0 * unit(rng);
    if (unit(rng) < 0.6) {
      const cv::RotatedRect rect(centre,
                                 cv::Size2f(size, size * static_cast<float>(0.4 + unit(rng))),
                                 static_cast<float>(unit(rng) * 180.0));
      cv::Point2f corners_f[4];
      rect.points(corners_f);
      cv::Point corners[4];
      for (int i = 0; i < 4; ++i)
        corners[i] = cv::Point(cvRound(corners_f[i].x), cvRound(corners_f[i].y));
      cv::fillConvexPoly(image, corners, 4, cv::Scalar(grey), cv::LINE_AA);
    } else {
      cv::ellipse(image,
                  cv::RotatedRect(centre, cv::Size2f(size, size * 0.6f),
                                  static_cast<float>(unit(rng) * 180.0)),
                  cv::Scalar(grey), cv::FILLED, cv::LINE_AA);
    }
  }
  cv::Mat blurred;
  cv::GaussianBlur(image, blurred, cv::Size(0, 0), blur_sigma_px);
  cv::Mat out;
  blurred.convertTo(out, CV_8U);
  return out;
}

cv::Mat RenderPlane(const TexturedPlane& plane, const sensors::Camera& camera,
                    const core::SE3& T_W_C) {
  LONGMAP_CHECK(plane.texture.type() == CV_8UC1, "texture must be CV_8UC1");
  constexpr float kMissed = -1e6f;  // map value of a ray that misses the plane
  cv::Mat map_x(camera.height(), camera.width(), CV_32F),
      map_y(camera.height(), camera.width(), CV_32F);
  const double half_w = 0.5 * plane.texture.cols, half_h = 0.5 * plane.texture.rows;
  for (int v = 0; v < camera.height(); ++v) {
    for (int u = 0; u < camera.width(); ++u) {
      Eigen::Vector3d p_W;
      if (PlanePoint(plane, camera, T_W_C, Eigen::Vector2d(u, v), &p_W)) {
        map_x.at<float>(v, u) = static_cast<float>(p_W.x() * plane.texels_per_m + half_w);
        map_y.at<float>(v, u) = static_cast<float>(p_W.y() * plane.texels_per_m + half_h);
      } else {
        map_x.at<float>(v, u) = kMissed;
        map_y.at<float>(v, u) = kMissed;
      }
    }
  }
  cv::Mat rendered;
  cv::remap(plane.texture, rendered, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
  // Rays that miss the plane are black (remap would reflect them back into the texture).
  for (int v = 0; v < camera.height(); ++v) {
    for (int u = 0; u < camera.width(); ++u) {
      if (map_x.at<float>(v, u) == kMissed) rendered.at<uint8_t>(v, u) = 0;
    }
  }
  return rendered;
}

bool TransferPixel(const TexturedPlane& plane, const sensors::Camera& camera_a,
                   const core::SE3& T_W_Ca, const Eigen::Vector2d& uv_a,
                   const sensors::Camera& camera_b, const core::SE3& T_W_Cb,
                   Eigen::Vector2d* uv_b) {
  Eigen::Vector3d p_W;
  if (!PlanePoint(plane, camera_a, T_W_Ca, uv_a, &p_W)) return false;
  return camera_b.Project(T_W_Cb.Inverse() * p_W, uv_b);
}

sensors::Camera PinholeCamera(int width, int height, double focal_px) {
  return sensors::Camera::Create(
             sensors::CameraModelType::kPinholeRadtan, width, height,
             {focal_px, focal_px, 0.5 * (width - 1), 0.5 * (height - 1), 0.0, 0.0, 0.0, 0.0})
      .value();
}

sensors::Camera FisheyeCamera(int width, int height, double focal_px) {
  return sensors::Camera::Create(
             sensors::CameraModelType::kPinholeEquidistant, width, height,
             {focal_px, focal_px, 0.5 * (width - 1), 0.5 * (height - 1), 0.01, -0.004, 0.0005, 0.0})
      .value();
}

}  // namespace longmap::features::testing
