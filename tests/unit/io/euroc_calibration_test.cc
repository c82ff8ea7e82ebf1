#include "shared/io/euroc_calibration.h"

#include <gtest/gtest.h>

#include "tests/testing/pose_matchers.h"
#include "tests/unit/io/io_test_util.h"

namespace longmap::io {
namespace {

using testing::TempFolder;
using testing::ExpectMalformedRejected;
using testing::MalformedCase;
using testing::MalformedCaseName;
using testing::Replace;
using testing::WriteText;

// mav0/cam0/sensor.yaml of the EuRoC MAV dataset (MH_01_easy), verbatim.
constexpr const char* kEurocCam0Yaml = R"(# General sensor definitions.
sensor_type: camera
comment: VI-Sensor cam0 (MT9M034)

# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
         0.0, 0.0, 0.0, 1.0]

# Camera specific definitions.
rate_hz: 20
resolution: [752, 480]
camera_model: pinhole
intrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv
distortion_model: radial-tangential
distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
)";

// mav0/imu0/sensor.yaml of the EuRoC MAV dataset, verbatim.
constexpr const char* kEurocImu0Yaml = R"(#Default imu sensor yaml file
sensor_type: imu
comment: VI-Sensor IMU (ADIS16448)

# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [1.0, 0.0, 0.0, 0.0,
         0.0, 1.0, 0.0, 0.0,
         0.0, 0.0, 1.0, 0.0,
         0.0, 0.0, 0.0, 1.0]
rate_hz: 200

# inertial sensor noise model parameters (static)
gyroscope_noise_density: 1.6968e-04     # [ rad / s / sqrt(Hz) ]   ( gyro "white noise" )
gyroscope_random_walk: 1.9393e-05       # [ rad / s^2 / sqrt(Hz) ] ( gyro bias diffusion )
accelerometer_noise_density: 2.0000e-3  # [ m / s^2 / sqrt(Hz) ]   ( accel "white noise" )
accelerometer_random_walk: 3.0000e-3    # [ m / s^3 / sqrt(Hz) ].  ( accel bias diffusion )
)";

TEST(EurocCalibrationTest, ReadsTheRealCam0SensorYaml) {
  TempFolder dir;
  const std::string path = dir.Join("sensor.yaml");
  WriteText(path, kEurocCam0Yaml);
  core::Expected<EurocCameraYaml> cam = ReadEurocCameraYaml(path);
  ASSERT_TRUE(cam.ok()) << cam.status().ToString();
  EXPECT_EQ(cam->camera.type(), sensors::CameraModelType::kPinholeRadtan);
  EXPECT_EQ(cam->camera.width(), 752);
  EXPECT_EQ(cam->camera.height(), 480);
  const std::vector<double> expected = {458.654,     457.296,    367.215,    248.375,
                                        -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  EXPECT_EQ(cam->camera.params(), expected);
  EXPECT_EQ(cam->rate_hz, 20.0);
  EXPECT_EQ(cam->time_offset_ns, 0);
  EXPECT_NEAR(cam->T_B_S.t().x(), -0.0216401454975, 1e-15);
  EXPECT_NEAR(cam->T_B_S.t().y(), -0.064676986768, 1e-15);
  EXPECT_NEAR(cam->T_B_S.t().z(), 0.00981073058949, 1e-15);
  // The file's rotation is orthonormal to ~1e-9, so projecting it onto SO(3) moves it that much.
  EXPECT_NEAR(cam->T_B_S.R()(0, 1), -0.999880929698, 1e-8);
  EXPECT_NEAR(cam->T_B_S.R()(1, 0), 0.999557249008, 1e-8);
  EXPECT_NEAR(cam->T_B_S.R()(2, 2), 0.999660727178, 1e-8);
}

TEST(EurocCalibrationTest, ReadsTheRealImu0SensorYaml) {
  TempFolder dir;
  const std::string path = dir.Join("sensor.yaml");
  WriteText(path, kEurocImu0Yaml);
  core::Expected<EurocImuYaml> imu = ReadEurocImuYaml(path);
  ASSERT_TRUE(imu.ok()) << imu.status().ToString();
  EXPECT_EQ(imu->imu.rate_hz, 200.0);
  EXPECT_EQ(imu->imu.noise.gyro_noise_density, 1.6968e-04);
  EXPECT_EQ(imu->imu.noise.gyro_random_walk, 1.9393e-05);
  EXPECT_EQ(imu->imu.noise.accel_noise_density, 2.0e-3);
  EXPECT_EQ(imu->imu.noise.accel_random_walk, 3.0e-3);
  EXPECT_TRUE(longmap::testing::PosesNear(imu->T_B_S, core::SE3::Identity(), 0.0, 0.0));
}

TEST(EurocCalibrationTest, RigExtrinsicsAreRelativeToTheImuBodyPose) {
  TempFolder dir;
  // IMU at (1, 0, 0) in the body frame, camera at (1, 2, 3), both unrotated: T_I_C.t = (0, 2, 3).
  WriteText(dir.Join("mav0/imu0/sensor.yaml"),
            Replace(kEurocImu0Yaml, "data: [1.0, 0.0, 0.0, 0.0,", "data: [1.0, 0.0, 0.0, 1.0,"));
  WriteText(dir.Join("mav0/cam0/sensor.yaml"),
            Replace(kEurocCam0Yaml,
                    R"(data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,)",
                    "data: [1, 0, 0, 1,  0, 1, 0, 2,  0, 0, 1, 3,"));
  core::Expected<sensors::Rig> rig = ReadEurocRig(dir.Join("mav0"));
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  ASSERT_EQ(rig->cameras.size(), 1u);
  EXPECT_EQ(rig->cameras[0].label, "cam0");
  EXPECT_EQ(rig->imu.label, "imu0");
  EXPECT_TRUE(longmap::testing::PosesNear(
      rig->cameras[0].T_I_C, core::SE3(Eigen::Quaterniond::Identity(), {0.0, 2.0, 3.0}), 1e-15,
      1e-15));
}

TEST(EurocCalibrationTest, RigRoundTripsEveryCameraModelAndTheTimeOffset) {
  TempFolder dir;
  const sensors::Rig rig = testing::MakeTestRig(3);
  ASSERT_TRUE(WriteEurocRig(dir.Join("mav0"), rig).ok());
  core::Expected<sensors::Rig> read = ReadEurocRig(dir.Join("mav0"));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  testing::ExpectCamerasAndExtrinsicsEqual(rig, *read);
  testing::ExpectImuNoiseEqual(rig.imu, read->imu);
  EXPECT_EQ(read->imu.rate_hz, rig.imu.rate_hz);
  EXPECT_EQ(read->time_offset_ns, rig.time_offset_ns);
  for (const auto& camera : read->cameras) EXPECT_EQ(camera.rate_hz, 20.0);
}

TEST(EurocCalibrationTest, WritesEurocsExactLayout) {
  TempFolder dir;
  sensors::RigCamera camera{
      "cam0",
      testing::MakeCamera(sensors::CameraModelType::kPinholeRadtan, 752, 480,
                          {458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907,
                           0.00019359, 1.76187114e-05}),
      core::SE3(Eigen::Quaterniond::Identity(), {-0.0216401454975, 0.5, 2.0}), 20.0};
  ASSERT_TRUE(WriteEurocCameraYaml(dir.Join("sensor.yaml"), camera, 0).ok());
  EXPECT_EQ(testing::ReadText(dir.Join("sensor.yaml")), R"(# General sensor definitions.
sensor_type: camera
comment: cam0

# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [1.0, 0.0, 0.0, -0.0216401454975,
         0.0, 1.0, 0.0, 0.5,
         0.0, 0.0, 1.0, 2.0,
         0.0, 0.0, 0.0, 1.0]

# Camera specific definitions.
rate_hz: 20
resolution: [752, 480]
camera_model: pinhole
intrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv
distortion_model: radial-tangential
distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
)");
}

TEST(EurocCalibrationTest, NumbersAreFloatsForYaml11Readers) {
  TempFolder dir;
  sensors::ImuCalibration imu;
  imu.noise.gyro_random_walk = 1e-05;  // shortest text "1e-05" would be a string for PyYAML
  ASSERT_TRUE(WriteEurocImuYaml(dir.Join("sensor.yaml"), imu).ok());
  EXPECT_NE(testing::ReadText(dir.Join("sensor.yaml")).find("gyroscope_random_walk: 1.0e-05 "),
            std::string::npos);
}

// Each malformed file is rejected with the file, the line and the key.
class EurocMalformedTest : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(EurocMalformedTest, IsRejectedWithFileLineAndKey) {
  ExpectMalformedRejected("sensor.yaml", GetParam(),
                          [](const std::string& path) { return ReadEurocCameraYaml(path); });
}

INSTANTIATE_TEST_SUITE_P(
    Cases, EurocMalformedTest,
    ::testing::Values(
        MalformedCase{"MissingKey",
                      Replace(kEurocCam0Yaml, "resolution: [752, 480]\n", ""),
                      "2: key 'resolution' is required but missing"},
        MalformedCase{"WrongType",
                      Replace(kEurocCam0Yaml, "rate_hz: 20", "rate_hz: [20]"),
                      "15: key 'rate_hz' must be a number"},
        MalformedCase{"BadNumber",
                      Replace(kEurocCam0Yaml, "457.296,", "457.29.6,"),
                      "18: key 'intrinsics[1]' must be a number, got '457.29.6'"},
        MalformedCase{"BadInteger",
                      Replace(kEurocCam0Yaml, "[752, 480]", "[752, 480.5]"),
                      "16: key 'resolution[1]' must be an integer, got '480.5'"},
        MalformedCase{"UnknownKey",
                      Replace(kEurocCam0Yaml, "camera_model: pinhole\n",
                              "camera_model: pinhole\ncamera_modle: pinhole\n"),
                      "18: key 'camera_modle' is not a known option"},
        MalformedCase{"WrongCoefficientCount",
                      Replace(kEurocCam0Yaml, ", 1.76187114e-05]", "]"),
                      "20: key 'distortion_coefficients' must have 4 numbers for "
                      "radial-tangential, got 3"},
        MalformedCase{"UnknownDistortion",
                      Replace(kEurocCam0Yaml, "radial-tangential", "plumb_bob"),
                      "19: key 'distortion_model' must be radial-tangential, equidistant or "
                      "fov, got 'plumb_bob'"},
        MalformedCase{"MatrixShape",
                      Replace(kEurocCam0Yaml, "rows: 4", "rows: 3"),
                      "8: key 'T_BS.rows' must be 4, got 3"},
        MalformedCase{"NotARotation",
                      Replace(kEurocCam0Yaml, "0.0148655429818, -0.999880929698",
                              "0.5148655429818, -0.999880929698"),
                      "7: key 'T_BS' rotation block is not a rotation (|R^T R - I| = 0.755, det = "
                      "1.01)"},
        MalformedCase{"ImuFileAsCamera",
                      Replace(kEurocCam0Yaml, "sensor_type: camera", "sensor_type: imu"),
                      "2: key 'sensor_type' must be 'camera', got 'imu'"},
        MalformedCase{"PrincipalPointOutside",
                      Replace(kEurocCam0Yaml, "367.215", "967.215"),
                      "18: key 'intrinsics': pinhole-radtan camera: principal point cx = "
                      "967.215: expected inside the image, in [-0.5, 751.5)"}),
    MalformedCaseName);

TEST(EurocCalibrationTest, MissingFileIsNamed) {
  core::Expected<EurocCameraYaml> cam = ReadEurocCameraYaml("/nonexistent/cam0/sensor.yaml");
  ASSERT_FALSE(cam.ok());
  EXPECT_EQ(cam.status().code(), core::StatusCode::kNotFound);
  EXPECT_EQ(cam.status().message(), "/nonexistent/cam0/sensor.yaml: cannot open yaml file");
}

TEST(EurocCalibrationTest, CamerasMustAgreeOnTheTimeOffset) {
  TempFolder dir;
  sensors::Rig rig = testing::MakeTestRig(2);
  ASSERT_TRUE(WriteEurocRig(dir.Join("mav0"), rig).ok());
  ASSERT_TRUE(WriteEurocCameraYaml(dir.Join("mav0/cam1/sensor.yaml"), rig.cameras[1], 5).ok());
  core::Expected<sensors::Rig> read = ReadEurocRig(dir.Join("mav0"));
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().message(),
            dir.Join("mav0/cam1/sensor.yaml") +
                ": key 'timeshift_cam_imu' is 5 ns but cam0 has -1234567 ns; a rig has one "
                "camera-IMU time offset");
}

}  // namespace
}  // namespace longmap::io
