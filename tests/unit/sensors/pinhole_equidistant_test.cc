#include "shared/sensors/pinhole_equidistant.h"

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "shared/sensors/camera.h"
#include "tests/unit/sensors/opencv_reference.h"
#include "tests/unit/sensors/test_cameras.h"

namespace longmap::sensors {
namespace {

using testing::TumViLikeFisheye;

TEST(PinholeEquidistant, ProjectsHandComputedPoints) {
  const Camera camera = TumViLikeFisheye();  // fx = fy = 190.97, c = (254.93, 256.90)
  Eigen::Vector2d uv;
  // p_C = (1, 0, 1): theta = pi/4 = 0.7853981633974483,
  //   theta_d = theta (1 - 0.00228 theta^2 + 0.00384 theta^4 - 0.00415 theta^6 + 0.00138 theta^8)
  //           = 0.7853981633974483 * 0.9992804552009521 = 0.7848330342337939
  //   u = 254.93 + 190.97 * 0.7848330342337939 = 404.8095645476276, v = cy
  ASSERT_TRUE(camera.Project({1.0, 0.0, 1.0}, &uv));
  EXPECT_NEAR(uv.x(), 404.8095645476276, 1e-9);
  EXPECT_NEAR(uv.y(), 256.90, 1e-12);
  // p_C = (0, 2, 0), 90 deg: theta_d = (pi/2) * 1.0065615393271465 = 1.5811031686680985,
  //   v = 256.90 + 190.97 * 1.5811031686680985 = 558.8432721205468
  ASSERT_TRUE(camera.Project({0.0, 2.0, 0.0}, &uv));
  EXPECT_NEAR(uv.x(), 254.93, 1e-12);
  EXPECT_NEAR(uv.y(), 558.8432721205468, 1e-9);
  // p_C = (-1, 0, -1), 135 deg: theta_d = (3 pi/4) * 1.7064976075297427 = 4.020840260387998,
  //   u = 254.93 - 190.97 * 4.020840260387998 = -512.9298645262959 (outside the image)
  ASSERT_TRUE(camera.Project({-1.0, 0.0, -1.0}, &uv));
  EXPECT_NEAR(uv.x(), -512.9298645262959, 1e-9);
  EXPECT_NEAR(uv.y(), 256.90, 1e-12);
  EXPECT_FALSE(camera.IsInImage(uv));
}

TEST(PinholeEquidistant, WithoutDistortionIsTheIdealEquidistantLens) {
  // r_d = f theta exactly, at any angle up to (not including) 180 deg.
  const Camera camera = Camera::Create(CameraModelType::kPinholeEquidistant, 800, 800,
                                       {200, 200, 400, 400, 0, 0, 0, 0})
                            .value();
  for (const double theta : {0.0, 0.1, 1.0, 1.5, 2.0, 3.0}) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(camera.Project({0.0, 3.0 * std::sin(theta), 3.0 * std::cos(theta)}, &uv));
    EXPECT_NEAR(uv.y(), 400.0 + 200.0 * theta, 1e-9) << theta;
  }
}

TEST(PinholeEquidistant, MatchesOpenCvFisheyeInFrontOfTheCamera) {
  const Camera camera = TumViLikeFisheye();
  const std::vector<cv::Point3d> object_points =
      testing::RandomPointsInFront(/*seed=*/11, /*max_tan=*/3.0);
  const cv::Vec4d D(camera.params()[4], camera.params()[5], camera.params()[6], camera.params()[7]);
  std::vector<cv::Point2d> image_points;
  cv::fisheye::projectPoints(object_points, image_points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                             testing::OpenCvCameraMatrix(camera), D);
  testing::ExpectProjectsAsOpenCv(camera, object_points, image_points);
}

TEST(PinholeEquidistant, DomainEndsWhereThePolynomialFolds) {
  // The TUM-VI-like polynomial increases up to pi: every ray but the backward axis projects.
  const PinholeEquidistantModel tum(TumViLikeFisheye().params());
  EXPECT_EQ(tum.max_theta(), std::numbers::pi);
  Eigen::Vector2d uv;
  EXPECT_TRUE(tum.Project({0.3, -0.1, -2.0}, &uv));  // 171 deg off axis, far outside the image
  EXPECT_FALSE(tum.Project({0.0, 0.0, -1.0}, &uv));
  EXPECT_FALSE(tum.Project({0.0, 0.0, 0.5 * kMinEquidistantNorm}, &uv));
  EXPECT_TRUE(tum.Project({0.0, 0.0, 2.0 * kMinEquidistantNorm}, &uv));

  // k1 = -0.1: theta_d' = 1 - 0.3 theta^2 = 0 at theta = 1 / sqrt(0.3) = 1.8257418583505538,
  // where theta_d = theta (1 - 0.1 / 0.3) = 1.2171612389003692.
  const PinholeEquidistantModel folding(std::vector<double>{250, 250, 320, 240, -0.1, 0, 0, 0});
  EXPECT_NEAR(folding.max_theta(), 1.8257418583505538, 1e-12);
  EXPECT_NEAR(folding.max_theta_d(), 1.2171612389003692, 1e-12);
  const double inside = 1.8257418583505538 - 1e-6;
  const double outside = 1.8257418583505538 + 1e-6;
  EXPECT_TRUE(folding.Project({std::sin(inside), 0.0, std::cos(inside)}, &uv));
  EXPECT_FALSE(folding.Project({std::sin(outside), 0.0, std::cos(outside)}, &uv));
  // A pixel beyond the fold's radius (1.2172 * 250 = 304.3 px from the centre) cannot be
  // unprojected; one inside it can.
  Eigen::Vector3d bearing;
  EXPECT_FALSE(folding.Unproject({320.0 + 305.0, 240.0}, &bearing));
  ASSERT_TRUE(folding.Unproject({320.0 + 300.0, 240.0}, &bearing));
  ASSERT_TRUE(folding.Project(bearing, &uv));
  EXPECT_NEAR(uv.x(), 620.0, 1e-6);
}

}  // namespace
}  // namespace longmap::sensors
