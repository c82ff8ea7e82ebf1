#include "shared/sensors/fov.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "shared/sensors/camera.h"
#include "tests/testing/jacobian_check.h"
#include "tests/unit/sensors/test_cameras.h"

namespace longmap::sensors {
namespace {

using longmap::testing::JacobianMatches;
using testing::Zr300Fisheye;

TEST(Fov, ProjectsHandComputedPoints) {
  const Camera camera = Zr300Fisheye();  // fx 255.9 fy 256.0 cx 315.7 cy 241.2 w 0.925
  Eigen::Vector2d uv;
  // p_C = (1, 0, 1): r = 1, a = 2 tan(0.4625) = 0.9971326215538562,
  //   r_d = atan(0.9971326215538562) / 0.925 = 0.7839624167449945 / 0.925 = 0.8475269370216156
  //   u = 315.7 + 255.9 * 0.8475269370216156 = 532.5821431838315, v = cy
  ASSERT_TRUE(camera.Project({1.0, 0.0, 1.0}, &uv));
  EXPECT_NEAR(uv.x(), 532.5821431838315, 1e-9);
  EXPECT_NEAR(uv.y(), 241.2, 1e-12);
  // r = 0.5 is a fixed point for every w: atan(2 tan(w/2) * 0.5) / w = (w/2) / w = 0.5.
  // p_C = (0.6, 0.8, 2): m = (0.3, 0.4), u = 315.7 + 255.9 * 0.3, v = 241.2 + 256 * 0.4.
  ASSERT_TRUE(camera.Project({0.6, 0.8, 2.0}, &uv));
  EXPECT_NEAR(uv.x(), 392.47, 1e-9);
  EXPECT_NEAR(uv.y(), 343.6, 1e-9);
  for (const double w : {0.01, 0.5, 1.5, 3.0}) {
    const FovModel model(std::vector<double>{100, 100, 50, 50, w});
    ASSERT_TRUE(model.Project({0.3, 0.4, 1.0}, &uv));
    EXPECT_NEAR(uv.x(), 80.0, 1e-12) << w;
    EXPECT_NEAR(uv.y(), 90.0, 1e-12) << w;
  }
}

TEST(Fov, OnTheAxisTheJacobianIsThePinholeScaledByAOverW) {
  // r -> 0: md = (a / w) m, so d uv / d p_C at (0, 0, z) = (a / w) [fx/z 0 0; 0 fy/z 0].
  const Camera camera = Zr300Fisheye();
  const double a_over_w = 2.0 * std::tan(0.4625) / 0.925;
  Eigen::Vector2d uv;
  ProjectionJacobianPoint J;
  ProjectionJacobianParams J_params;
  ASSERT_TRUE(camera.Project({0.0, 0.0, 2.0}, &uv, &J, &J_params));
  ProjectionJacobianPoint expected;
  expected << a_over_w * 255.9 / 2.0, 0, 0, 0, a_over_w * 256.0 / 2.0, 0;
  EXPECT_LT((J - expected).norm(), 1e-12);
  // And on the axis nothing depends on w.
  EXPECT_EQ(J_params(0, 4), 0.0);
  EXPECT_EQ(J_params(1, 4), 0.0);
}

TEST(Fov, SmallWBecomesThePinhole) {
  // w -> 0: r_d = r + w^2 (r/12 - r^3/3) + O(w^4), so at w = 1e-9 the model is the pinhole.
  const Camera camera =
      Camera::Create(CameraModelType::kFov, 640, 480, {300, 310, 320, 240, 1e-9}).value();
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.5, -0.2, 1.0), Eigen::Vector3d(-3, 2, 1.5), Eigen::Vector3d(0, 0, 1)}) {
    Eigen::Vector2d uv;
    ASSERT_TRUE(camera.Project(p, &uv));
    EXPECT_NEAR(uv.x(), 320 + 300 * p.x() / p.z(), 1e-9);
    EXPECT_NEAR(uv.y(), 240 + 310 * p.y() / p.z(), 1e-9);
  }
  EXPECT_TRUE(testing::RoundTripsOnGrid(camera, 8, 1e-6));
}

TEST(Fov, WJacobianIsRightAcrossTheSmallWSeries) {
  // d f / d w uses a series below w = 1e-2 and the closed form above; both must match central
  // differences, on and off the axis. The tolerance is near the differences' own accuracy
  // (~4e-8 px at h = 1e-6) so that a wrong w^3 term of the series (1e-6 px here) shows.
  for (const double w : {1e-5, 1e-3, 0.0099, 0.0101, 0.3, 2.5}) {
    const std::vector<double> params = {300, 310, 320, 240, w};
    const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(params.data(), 5);
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.3, -0.2, 1.0), Eigen::Vector3d(2, 1, 0.5),
                                     Eigen::Vector3d(1e-7, 0, 1)}) {
      Eigen::Vector2d uv;
      ProjectionJacobianParams J;
      ASSERT_TRUE(FovModel(params).Project(p, &uv, nullptr, &J));
      EXPECT_TRUE(JacobianMatches(
          J,
          [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
            Eigen::Vector2d out;
            EXPECT_TRUE(FovModel(std::vector<double>(v.data(), v.data() + 5)).Project(p, &out));
            return out;
          },
          x, /*abs_tol=*/2e-7, /*rel_tol=*/1e-6, /*h=*/std::min(1e-6, 0.1 * w)))
          << "w = " << w << ", p_C = " << p.transpose();
    }
  }
}

TEST(Fov, PixelsBeyondTheModelsHorizonDoNotUnproject) {
  // r_d < pi / (2 w) = 1.6981 for w = 0.925: 1.75 * fx right of the centre is past it.
  const Camera camera = Zr300Fisheye();
  Eigen::Vector3d bearing;
  EXPECT_FALSE(camera.Unproject({315.7 + 1.75 * 255.9, 241.2}, &bearing));
  ASSERT_TRUE(camera.Unproject({315.7 + 1.65 * 255.9, 241.2}, &bearing));
  EXPECT_GT(bearing.z(), 0.0);
  // The principal point is the optical axis.
  ASSERT_TRUE(camera.Unproject({315.7, 241.2}, &bearing));
  EXPECT_EQ(bearing, Eigen::Vector3d::UnitZ());
}

}  // namespace
}  // namespace longmap::sensors
