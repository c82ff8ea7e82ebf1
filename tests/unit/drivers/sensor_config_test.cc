// Every rig file in config/sensors/ loads (io::ReadRigCalibration, the reader
// `longmap record` uses) and validates; the ZR300 and Tango files hold the numbers their
// comments cite, and the ZR300's FOV fit reproduces maplab's Kalibr model of the same lens.

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "drivers/source_config.h"
#include "shared/io/calibration.h"

namespace longmap::drivers {
namespace {

const std::string kSensorsDir = std::string(LONGMAP_SOURCE_DIR) + "/config/sensors";

TEST(SensorConfigTest, EveryFileInConfigSensorsLoadsAndValidates) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kSensorsDir)) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    const core::Expected<sensors::Rig> rig = io::ReadRigCalibration(entry.path().string());
    ASSERT_TRUE(rig.ok()) << entry.path() << ": " << rig.status().ToString();
    EXPECT_TRUE(rig->Validate().ok()) << entry.path();
    EXPECT_EQ(rig->label, entry.path().stem().string());
    EXPECT_GE(rig->cameras.size(), 1u);
  }
  EXPECT_GE(files, 2);  // zr300, tango (and the simulator's sim, euroc)
}

TEST(SensorConfigTest, Zr300IsAFovFisheyeWithMaplabsNoiseDensities) {
  const core::Expected<sensors::Rig> rig = io::ReadRigCalibration(kSensorsDir + "/zr300.yaml");
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  ASSERT_EQ(rig->cameras.size(), 1u);
  const sensors::Camera& camera = rig->cameras[0].camera;
  EXPECT_EQ(camera.type(), sensors::CameraModelType::kFov);
  EXPECT_EQ(camera.width(), 640);
  EXPECT_EQ(camera.height(), 480);
  EXPECT_NEAR(camera.fx(), 255.0, 5.0);
  EXPECT_NEAR(camera.params()[4], 0.92, 0.01);  // w
  EXPECT_DOUBLE_EQ(rig->cameras[0].rate_hz, 30.0);
  EXPECT_DOUBLE_EQ(rig->imu.noise.accel_noise_density, 0.0188);
  EXPECT_DOUBLE_EQ(rig->imu.noise.accel_random_walk, 1.2589e-2);
  EXPECT_DOUBLE_EQ(rig->imu.noise.gyro_noise_density, 7.309e-4);
  EXPECT_DOUBLE_EQ(rig->imu.noise.gyro_random_walk, 1.413e-2);
  EXPECT_DOUBLE_EQ(rig->imu.rate_hz, 200.0);
  // maplab's T_B_C: fisheye axes nearly the IMU's, 1.9 cm away.
  EXPECT_NEAR(rig->cameras[0].T_I_C.t().norm(), 0.01946, 1e-4);
  EXPECT_GT(rig->cameras[0].T_I_C.R()(2, 2), 0.9998);
}

// The FOV parameters were fitted to maplab's pinhole-equidistant calibration of a ZR300
// (ncamera-zr300.yaml); both models must send every ray inside the image to the same pixel. The
// equidistant model is evaluated here by its formula, theta_d = theta (1 + k1 theta^2 + k2
// theta^4 + k3 theta^6 + k4 theta^8), u = fu theta_d x / r + cu: sensors::Camera rightly refuses
// maplab's parameters, whose polynomial folds back before the image corners (at ~85 deg).
TEST(SensorConfigTest, Zr300FovFitMatchesMaplabsKalibrCalibrationToAFifthOfAPixel) {
  const core::Expected<sensors::Rig> rig = io::ReadRigCalibration(kSensorsDir + "/zr300.yaml");
  ASSERT_TRUE(rig.ok());
  const sensors::Camera& fov = rig->cameras[0].camera;
  const double fu = 278.307290739033, fv = 278.4918046534908;
  const double cu = 315.4152311480204, cv = 234.1952741200738;
  const double k[4] = {0.009021128160543755, -0.02923106982675979, 0.03575099139197932,
                       -0.01305653026438099};
  double max_error_px = 0.0;
  int rays = 0;
  // Up to 66 deg off axis (the fit covered 0..66.5, the farthest image edge), all around.
  for (double theta_deg = 1.0; theta_deg <= 66.0; theta_deg += 1.0) {
    for (double phi_deg = 0.0; phi_deg < 360.0; phi_deg += 5.0) {
      const double theta = theta_deg * M_PI / 180.0, phi = phi_deg * M_PI / 180.0;
      const Eigen::Vector3d ray(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                std::cos(theta));
      const double t2 = theta * theta;
      const double theta_d = theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))));
      const Eigen::Vector2d maplab(fu * theta_d * std::cos(phi) + cu,
                                   fv * theta_d * std::sin(phi) + cv);
      if (!fov.IsInImage(maplab)) continue;
      Eigen::Vector2d uv;
      ASSERT_TRUE(fov.Project(ray, &uv));
      max_error_px = std::max(max_error_px, (uv - maplab).norm());
      ++rays;
    }
  }
  EXPECT_GT(rays, 2000);
  // Radial fit residual 0.15 px max; fx and fy were scaled from maplab's fu and fv alike.
  EXPECT_LT(max_error_px, 0.2);
  std::printf("zr300 FOV vs maplab equidistant: max %.3f px over %d rays\n", max_error_px, rays);
}

TEST(SensorConfigTest, TangoIsMaplabsYellowstoneCalibration) {
  const core::Expected<sensors::Rig> rig = io::ReadRigCalibration(kSensorsDir + "/tango.yaml");
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  ASSERT_EQ(rig->cameras.size(), 1u);
  const sensors::Camera& camera = rig->cameras[0].camera;
  EXPECT_EQ(camera.type(), sensors::CameraModelType::kFov);
  EXPECT_DOUBLE_EQ(camera.fx(), 253.1453492590977);
  EXPECT_DOUBLE_EQ(camera.params()[4], 0.9287062670037372);
  // About 180 deg about x and a 13 deg tilt: the camera's z axis points down-backwards.
  const Eigen::Vector3d z_I = rig->cameras[0].T_I_C.R() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(std::asin(z_I.y()) * 180.0 / M_PI, 13.2, 0.1);
  EXPECT_DOUBLE_EQ(rig->imu.noise.gyro_noise_density, 7.309e-4);
}

TEST(SensorConfigTest, SectionedFileRefusesASecondImuFile) {
  const auto rig = io::ReadRigCalibration(kSensorsDir + "/zr300.yaml", kSensorsDir + "/tango.yaml");
  ASSERT_FALSE(rig.ok());
  EXPECT_EQ(rig.status().message(), kSensorsDir +
                                        "/zr300.yaml: holds its IMU section (imu0:); "
                                        "got the IMU file " +
                                        kSensorsDir + "/tango.yaml as well");
}

}  // namespace
}  // namespace longmap::drivers
