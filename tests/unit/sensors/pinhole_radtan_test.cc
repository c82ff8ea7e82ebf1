#include "shared/sensors/pinhole_radtan.h"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "shared/sensors/camera.h"
#include "tests/testing/jacobian_check.h"
#include "tests/unit/sensors/opencv_reference.h"
#include "tests/unit/sensors/test_cameras.h"

namespace longmap::sensors {
namespace {

using longmap::testing::JacobianMatches;
using testing::EurocCam0;

TEST(PinholeRadtan, ProjectsAHandComputedPoint) {
  // p_C = (0.5, -0.2, 2.0) with EuRoC cam0:
  //   m = (0.25, -0.1), r^2 = 0.0625 + 0.01 = 0.0725, r^4 = 0.00525625
  //   rad = 1 + k1 r^2 + k2 r^4 = 1 - 0.020547087975 + 0.0003887473616875 = 0.9798416593866874
  //   xd = 0.25 rad + 2 p1 (0.25)(-0.1) + p2 (0.0725 + 2 * 0.0625)
  //      = 0.24496041484667185 - 6.1998044985e-06 = 0.24495421504217335
  //   yd = -0.1 rad + p1 (0.0725 + 2 * 0.01) + 2 p2 (0.25)(-0.1)
  //      = -0.09798416593866874 + 1.702613943e-05 = -0.09796713979923875
  //   u = 458.654 xd + 367.215 = 479.56423054595297
  //   v = 457.296 yd + 248.375 = 203.57501883836733
  Eigen::Vector2d uv;
  ASSERT_TRUE(EurocCam0().Project({0.5, -0.2, 2.0}, &uv));
  EXPECT_NEAR(uv.x(), 479.56423054595297, 1e-9);
  EXPECT_NEAR(uv.y(), 203.57501883836733, 1e-9);
}

TEST(PinholeRadtan, MatchesOpenCvProjectPoints) {
  const Camera camera = EurocCam0();
  const std::vector<cv::Point3d> object_points =
      testing::RandomPointsInFront(/*seed=*/7, /*max_tan=*/1.2);
  const std::vector<double> dist = {testing::kEurocK1, testing::kEurocK2, testing::kEurocP1,
                                    testing::kEurocP2};
  std::vector<cv::Point2d> image_points;
  cv::projectPoints(object_points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                    testing::OpenCvCameraMatrix(camera), dist, image_points);
  testing::ExpectProjectsAsOpenCv(camera, object_points, image_points);
}

TEST(PinholeRadtan, FoldRadiusIsTheFirstRootOfTheRadialDerivative) {
  // d(r rad)/dr = 1 + 3 k1 u + 5 k2 u^2, u = r^2.
  // EuRoC: 9 k1^2 - 20 k2 = 0.7229 - 1.4792 < 0, no real root: monotonic everywhere.
  EXPECT_EQ(PinholeRadtanModel(EurocCam0().params()).max_r2(),
            std::numeric_limits<double>::infinity());
  // k1 = -0.3, k2 = 0: 1 - 0.9 u = 0 -> u = 1 / 0.9.
  const std::vector<double> barrel = {800, 800, 320, 240, -0.3, 0, 0, 0};
  EXPECT_NEAR(PinholeRadtanModel(barrel).max_r2(), 1.0 / 0.9, 1e-15);
  // k1 = -0.5, k2 = 0.05: 0.25 u^2 - 1.5 u + 1 = 0 -> u = 3 -+ sqrt(5); the first is 0.7639...
  EXPECT_NEAR(
      PinholeRadtanModel(std::vector<double>{800, 800, 320, 240, -0.5, 0.05, 0, 0}).max_r2(),
      0.7639320225002102, 1e-15);
  // k1 = 0, k2 = -0.1: 1 - 0.5 u^2 = 0 -> u = sqrt(2).
  EXPECT_NEAR(PinholeRadtanModel(std::vector<double>{800, 800, 320, 240, 0, -0.1, 0, 0}).max_r2(),
              std::sqrt(2.0), 1e-15);
  // Pincushion k1 > 0, k2 >= 0: never folds.
  EXPECT_EQ(PinholeRadtanModel(std::vector<double>{800, 800, 320, 240, 0.2, 0.01, 0, 0}).max_r2(),
            std::numeric_limits<double>::infinity());

  // Project is defined up to the fold and not beyond (r = 1.0541 at the fold).
  const Camera camera = Camera::Create(CameraModelType::kPinholeRadtan, 640, 480, barrel).value();
  Eigen::Vector2d uv;
  EXPECT_TRUE(camera.Project({1.05, 0.0, 1.0}, &uv));
  EXPECT_FALSE(camera.Project({1.06, 0.0, 1.0}, &uv));
  EXPECT_FALSE(camera.Project({0.0, -1.06, 1.0}, &uv));
  // z at or below the minimum depth is not projected.
  EXPECT_FALSE(camera.Project({0.0, 0.0, kMinProjectionDepth}, &uv));
  EXPECT_TRUE(camera.Project({0.0, 0.0, 2.0 * kMinProjectionDepth}, &uv));
}

TEST(PinholeRadtan, StrongDistortionStillInvertsOnTheWholeImage) {
  // Strong barrel close to its fold (corner at r_d = 0.5 of the 0.703 peak), and strong
  // tangential distortion.
  for (const std::vector<double>& params :
       {std::vector<double>{800, 800, 320, 240, -0.3, 0, 0, 0},
        std::vector<double>{400, 410, 300, 250, -0.25, 0.05, 0.01, -0.008}}) {
    const Camera camera = Camera::Create(CameraModelType::kPinholeRadtan, 640, 480, params).value();
    EXPECT_TRUE(testing::RoundTripsOnGrid(camera, 4, 1e-6));
  }
}

TEST(PinholeRadtan, TangentialJacobiansMatchCentralDifferences) {
  // EuRoC's p1, p2 are ~1e-4: here they are large enough that a wrong tangential term shows.
  const std::vector<double> params = {400, 410, 300, 250, -0.25, 0.05, 0.01, -0.008};
  const Camera camera = Camera::Create(CameraModelType::kPinholeRadtan, 640, 480, params).value();
  const Eigen::VectorXd x_params = Eigen::Map<const Eigen::VectorXd>(params.data(), 8);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.4, -0.3, 1.0), Eigen::Vector3d(-0.6, 0.5, 1.2),
                                   Eigen::Vector3d(1e-6, 2e-6, 1.0)}) {
    Eigen::Vector2d uv;
    ProjectionJacobianPoint J_p;
    ProjectionJacobianParams J_k;
    ASSERT_TRUE(camera.Project(p, &uv, &J_p, &J_k));
    EXPECT_TRUE(JacobianMatches(
        J_p,
        [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
          Eigen::Vector2d out;
          EXPECT_TRUE(camera.Project(Eigen::Vector3d(x), &out));
          return out;
        },
        p));
    EXPECT_TRUE(JacobianMatches(
        J_k,
        [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
          Eigen::Vector2d out;
          EXPECT_TRUE(
              PinholeRadtanModel(std::vector<double>(x.data(), x.data() + 8)).Project(p, &out));
          return out;
        },
        x_params));
  }
}

}  // namespace
}  // namespace longmap::sensors
