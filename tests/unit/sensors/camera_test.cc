#include "shared/sensors/camera.h"

#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <ostream>
#include <random>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "tests/testing/jacobian_check.h"
#include "tests/unit/sensors/test_cameras.h"

namespace longmap::sensors {
namespace {

using longmap::testing::JacobianMatches;
using testing::EurocCam0;
using testing::ImageGrid;
using testing::RoundTripsOnGrid;
using testing::TumViLikeFisheye;
using testing::Zr300Fisheye;

TEST(CameraModelName, RoundTripsAndCountsParams) {
  for (const CameraModelType type : {CameraModelType::kPinholeRadtan,
                                     CameraModelType::kPinholeEquidistant, CameraModelType::kFov}) {
    const auto parsed = CameraModelFromName(CameraModelName(type));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(parsed.value(), type);
  }
  EXPECT_STREQ(CameraModelName(CameraModelType::kPinholeRadtan), "pinhole-radtan");
  EXPECT_STREQ(CameraModelName(CameraModelType::kPinholeEquidistant), "pinhole-equidistant");
  EXPECT_STREQ(CameraModelName(CameraModelType::kFov), "fov");
  EXPECT_EQ(NumCameraParams(CameraModelType::kPinholeRadtan), 8);
  EXPECT_EQ(NumCameraParams(CameraModelType::kPinholeEquidistant), 8);
  EXPECT_EQ(NumCameraParams(CameraModelType::kFov), 5);
  EXPECT_STREQ(CameraParamName(CameraModelType::kPinholeRadtan, 6), "p1");
  EXPECT_STREQ(CameraParamName(CameraModelType::kPinholeEquidistant, 7), "k4");
  EXPECT_STREQ(CameraParamName(CameraModelType::kFov, 4), "w");
}

TEST(CameraModelName, UnknownAndAmbiguousNamesRejected) {
  for (const std::string name : {"fisheye", "radtan", "Pinhole-Radtan", ""}) {
    const auto parsed = CameraModelFromName(name);
    ASSERT_FALSE(parsed.ok()) << name;
    EXPECT_EQ(parsed.status().code(), core::StatusCode::kUnsupported);
    EXPECT_EQ(parsed.status().message(),
              "unknown camera model '" + name +
                  "': expected one of pinhole-radtan, pinhole-equidistant, fov");
  }
}

std::string CreateError(CameraModelType type, int width, int height, std::vector<double> params) {
  const auto camera = Camera::Create(type, width, height, std::move(params));
  if (camera.ok()) return "ok";
  EXPECT_EQ(camera.status().code(), core::StatusCode::kInvalidArgument);
  return camera.status().message();
}

TEST(CameraCreate, AcceptsTheRealCalibrations) {
  const Camera euroc = EurocCam0();
  EXPECT_EQ(euroc.type(), CameraModelType::kPinholeRadtan);
  EXPECT_EQ(euroc.width(), 752);
  EXPECT_EQ(euroc.height(), 480);
  EXPECT_DOUBLE_EQ(euroc.fx(), 458.654);
  EXPECT_DOUBLE_EQ(euroc.cy(), 248.375);
  EXPECT_DOUBLE_EQ(euroc.params()[7], testing::kEurocP2);
  EXPECT_DOUBLE_EQ(euroc.MeanFocalLength(), 0.5 * (458.654 + 457.296));
  EXPECT_EQ(TumViLikeFisheye().params().size(), 8u);
  EXPECT_EQ(Zr300Fisheye().params().size(), 5u);
}

TEST(CameraCreate, RejectsInvalidCalibrationsWithTheExactMessage) {
  const auto radtan = CameraModelType::kPinholeRadtan;
  const std::vector<double> euroc = EurocCam0().params();
  auto with = [&](int index, double value) {
    std::vector<double> p = euroc;
    p[index] = value;
    return p;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();

  EXPECT_EQ(CreateError(radtan, 0, 480, euroc),
            "pinhole-radtan camera: image size 0x480: expected width and height > 0");
  EXPECT_EQ(CreateError(radtan, 752, -1, euroc),
            "pinhole-radtan camera: image size 752x-1: expected width and height > 0");
  EXPECT_EQ(CreateError(radtan, 752, 480, {458.654, 457.296, 367.215, 248.375, -0.28}),
            "pinhole-radtan camera: expected 8 parameters (fx fy cx cy k1 k2 p1 p2), got 5");
  EXPECT_EQ(CreateError(CameraModelType::kFov, 640, 480, euroc),
            "fov camera: expected 5 parameters (fx fy cx cy w), got 8");
  EXPECT_EQ(CreateError(radtan, 752, 480, with(0, -458.654)),
            "pinhole-radtan camera: parameter fx = -458.654: expected > 0");
  EXPECT_EQ(CreateError(radtan, 752, 480, with(1, 0.0)),
            "pinhole-radtan camera: parameter fy = 0: expected > 0");
  EXPECT_EQ(CreateError(radtan, 752, 480, with(4, nan)),
            "pinhole-radtan camera: parameter k1 = nan: expected a finite number");
  EXPECT_EQ(CreateError(radtan, 752, 480, with(0, inf)),
            "pinhole-radtan camera: parameter fx = inf: expected a finite number");
  EXPECT_EQ(CreateError(radtan, 752, 480, with(2, 800.0)),
            "pinhole-radtan camera: principal point cx = 800: expected inside the image, in "
            "[-0.5, 751.5)");
  EXPECT_EQ(CreateError(radtan, 752, 480, with(3, -0.6)),
            "pinhole-radtan camera: principal point cy = -0.6: expected inside the image, in "
            "[-0.5, 479.5)");
  // The pixel-centre convention puts the image edge at -0.5: a principal point there is inside.
  EXPECT_EQ(CreateError(radtan, 752, 480, with(2, -0.5)), "ok");

  const std::vector<double> zr300 = Zr300Fisheye().params();
  const std::vector<std::pair<double, std::string>> bad_w = {
      {0.0, "0"}, {-0.1, "-0.1"}, {std::numbers::pi, "3.141592653589793"}, {4.0, "4"}};
  for (const auto& [w, w_text] : bad_w) {
    std::vector<double> p = zr300;
    p[4] = w;
    EXPECT_EQ(CreateError(CameraModelType::kFov, 640, 480, p),
              "fov camera: parameter w = " + w_text + ": expected in (0, pi)");
  }
}

TEST(CameraCreate, RejectsDistortionThatFoldsInsideTheImage) {
  // r (1 + k1 r^2) with k1 = -0.3 peaks at r^2 = 1 / 0.9, where r_d = 1.054 * 2/3 = 0.703; the
  // corner of a 640x480 image at f = 500 px is at r_d = |(320, 240)| / 500 = 0.8: beyond the fold.
  EXPECT_EQ(
      CreateError(CameraModelType::kPinholeRadtan, 640, 480, {500, 500, 320, 240, -0.3, 0, 0, 0}),
      "pinhole-radtan camera: distortion k1 = -0.3, k2 = 0, p1 = 0, p2 = 0 is not "
      "invertible at image corner (0, 0): the lens model folds back or ends inside the "
      "640x480 image");
  // At f = 800 px the corner is at r_d = 0.5, inside the fold.
  EXPECT_EQ(
      CreateError(CameraModelType::kPinholeRadtan, 640, 480, {800, 800, 320, 240, -0.3, 0, 0, 0}),
      "ok");
  // FOV with w = 2: the model's horizon pi / (2 w) = 0.785 lies inside the corner radius 0.8.
  EXPECT_EQ(CreateError(CameraModelType::kFov, 640, 480, {500, 500, 320, 240, 2.0}),
            "fov camera: distortion w = 2 is not invertible at image corner (0, 0): the lens "
            "model folds back or ends inside the 640x480 image");
  // Equidistant with k1 = -0.1 folds at theta = 1 / sqrt(0.3) where theta_d = 1.217; a corner at
  // |(320, 240)| / 250 = 1.6 is beyond it.
  EXPECT_EQ(CreateError(CameraModelType::kPinholeEquidistant, 640, 480,
                        {250, 250, 320, 240, -0.1, 0, 0, 0}),
            "pinhole-equidistant camera: distortion k1 = -0.1, k2 = 0, k3 = 0, k4 = 0 is not "
            "invertible at image corner (0, 0): the lens model folds back or ends inside the "
            "640x480 image");
}

TEST(Camera, IsInImageUsesPixelSquares) {
  const Camera camera = EurocCam0();
  EXPECT_TRUE(camera.IsInImage({0.0, 0.0}));
  EXPECT_TRUE(camera.IsInImage({-0.5, -0.5}));
  EXPECT_FALSE(camera.IsInImage({-0.5001, 10.0}));
  EXPECT_TRUE(camera.IsInImage({751.49, 479.49}));
  EXPECT_FALSE(camera.IsInImage({751.5, 100.0}));
  EXPECT_FALSE(camera.IsInImage({100.0, 479.5}));
  EXPECT_FALSE(camera.IsInImage({std::nan(""), 100.0}));
  // A margin of 10 px keeps [9.5, 741.5) x [9.5, 469.5).
  EXPECT_TRUE(camera.IsInImage({9.5, 9.5}, 10.0));
  EXPECT_FALSE(camera.IsInImage({9.4, 100.0}, 10.0));
  EXPECT_TRUE(camera.IsInImage({741.4, 469.4}, 10.0));
  EXPECT_FALSE(camera.IsInImage({741.5, 100.0}, 10.0));
}

// The checks every model passes, on each realistic calibration.
struct ModelCase {
  std::string name;
  std::function<Camera()> make;
  double max_angle_rad;  // the widest ray sampled for the point round trip
};

void PrintTo(const ModelCase& model_case, std::ostream* os) { *os << model_case.name; }

class CameraModelTest : public ::testing::TestWithParam<ModelCase> {};

TEST_P(CameraModelTest, ProjectUnprojectIsIdentityOnTheWholeImage) {
  const Camera camera = GetParam().make();
  EXPECT_TRUE(RoundTripsOnGrid(camera, /*step_px=*/4, /*tolerance_px=*/1e-6));
}

TEST_P(CameraModelTest, UnprojectProjectRecoversTheBearing) {
  const Camera camera = GetParam().make();
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> cos_angle(std::cos(GetParam().max_angle_rad), 1.0);
  std::uniform_real_distribution<double> azimuth(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> depth(0.2, 50.0);
  double max_error_rad = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const double c = cos_angle(rng);
    const double s = std::sqrt(1.0 - c * c);
    const double phi = azimuth(rng);
    const Eigen::Vector3d bearing(s * std::cos(phi), s * std::sin(phi), c);
    const Eigen::Vector3d p_C = depth(rng) * bearing;
    Eigen::Vector2d uv;
    ASSERT_TRUE(camera.Project(p_C, &uv)) << p_C.transpose();
    Eigen::Vector3d bearing2;
    ASSERT_TRUE(camera.Unproject(uv, &bearing2)) << uv.transpose();
    max_error_rad = std::max(max_error_rad, (bearing2 - bearing).norm());
  }
  EXPECT_LT(max_error_rad, 1e-10);
}

// Points for the Jacobian checks: the unprojected pixels of a coarse grid (corners included) at
// 2.5 m, the optical axis itself, and points ever closer to it (r -> 0).
std::vector<Eigen::Vector3d> JacobianPoints(const Camera& camera) {
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector2d& uv : ImageGrid(camera, 97)) {
    Eigen::Vector3d bearing;
    EXPECT_TRUE(camera.Unproject(uv, &bearing));
    points.push_back(2.5 * bearing);
  }
  points.emplace_back(0.0, 0.0, 1.0);
  // 6e-4 keeps s = a r < 1e-3 for fov, inside its series branch, where the rank-one term is
  // still large enough (~1e-5 px) for a wrong series to show.
  for (const double r : {1e-12, 1e-9, 1e-7, 1e-5, 6e-4, 1e-3}) {
    points.emplace_back(r, -0.7 * r, 1.0);
  }
  return points;
}

TEST_P(CameraModelTest, PointJacobianMatchesCentralDifferences) {
  const Camera camera = GetParam().make();
  for (const Eigen::Vector3d& p : JacobianPoints(camera)) {
    Eigen::Vector2d uv;
    ProjectionJacobianPoint J;
    ASSERT_TRUE(camera.Project(p, &uv, &J)) << p.transpose();
    Eigen::Vector2d uv_plain;
    ASSERT_TRUE(camera.Project(p, &uv_plain));
    EXPECT_EQ(uv, uv_plain);  // asking for Jacobians does not change the projection
    const auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      Eigen::Vector2d out;
      EXPECT_TRUE(camera.Project(Eigen::Vector3d(x), &out));
      return out;
    };
    EXPECT_TRUE(JacobianMatches(J, f, p)) << "at p_C = " << p.transpose();
  }
}

TEST_P(CameraModelTest, ParamJacobianMatchesCentralDifferences) {
  const Camera camera = GetParam().make();
  const Eigen::VectorXd params =
      Eigen::Map<const Eigen::VectorXd>(camera.params().data(), camera.params().size());
  for (const Eigen::Vector3d& p : JacobianPoints(camera)) {
    Eigen::Vector2d uv;
    ProjectionJacobianParams J;
    ASSERT_TRUE(camera.Project(p, &uv, nullptr, &J));
    ASSERT_EQ(J.cols(), NumCameraParams(camera.type()));
    const auto f = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
      const Camera perturbed = Camera::Create(camera.type(), camera.width(), camera.height(),
                                              std::vector<double>(x.data(), x.data() + x.size()))
                                   .value();
      Eigen::Vector2d out;
      EXPECT_TRUE(perturbed.Project(p, &out));
      return out;
    };
    EXPECT_TRUE(JacobianMatches(J, f, params)) << "at p_C = " << p.transpose();
  }
}

TEST_P(CameraModelTest, RejectsPointsBehindTheCameraAndDegenerateOnes) {
  const Camera camera = GetParam().make();
  Eigen::Vector2d uv;
  EXPECT_FALSE(camera.Project({0.0, 0.0, -1.0}, &uv));  // straight behind
  EXPECT_FALSE(camera.Project({0.0, 0.0, 0.0}, &uv));   // the centre of projection
  EXPECT_FALSE(camera.Project({0.1, 0.2, std::nan("")}, &uv));
  // The optical axis projects to the principal point.
  ASSERT_TRUE(camera.Project({0.0, 0.0, 3.0}, &uv));
  EXPECT_NEAR(uv.x(), camera.cx(), 1e-12);
  EXPECT_NEAR(uv.y(), camera.cy(), 1e-12);
  Eigen::Vector3d bearing;
  EXPECT_FALSE(camera.Unproject({std::nan(""), 10.0}, &bearing));
}

INSTANTIATE_TEST_SUITE_P(
    RealCalibrations, CameraModelTest,
    ::testing::Values(ModelCase{"EurocCam0Radtan", EurocCam0, 60.0 * std::numbers::pi / 180.0},
                      ModelCase{"TumViLikeEquidistant", TumViLikeFisheye,
                                115.0 * std::numbers::pi / 180.0},
                      ModelCase{"Zr300Fov", Zr300Fisheye, 88.0 * std::numbers::pi / 180.0}),
    [](const ::testing::TestParamInfo<ModelCase>& info) { return info.param.name; });

}  // namespace
}  // namespace longmap::sensors
