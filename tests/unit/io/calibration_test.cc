#include "shared/io/calibration.h"

#include <gtest/gtest.h>

#include "shared/io/euroc_calibration.h"
#include "shared/io/kalibr_calibration.h"
#include "shared/io/maplab_calibration.h"
#include "tests/unit/io/io_test_util.h"

namespace longmap::io {
namespace {

using testing::TempFolder;
using testing::WriteText;

// Every format written by our writers, in one folder.
class CalibrationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rig_ = testing::MakeTestRig(2);
    ASSERT_TRUE(WriteEurocRig(dir_.Join("asl/mav0"), rig_).ok());
    ASSERT_TRUE(WriteKalibrCamchain(dir_.Join("camchain.yaml"), rig_).ok());
    ASSERT_TRUE(WriteKalibrImu(dir_.Join("kalibr_imu.yaml"), rig_.imu).ok());
    ASSERT_TRUE(WriteMaplabNCamera(dir_.Join("ncamera.yaml"), rig_).ok());
    ASSERT_TRUE(WriteMaplabImu(dir_.Join("maplab_imu.yaml"), rig_.imu).ok());
  }

  TempFolder dir_;
  sensors::Rig rig_;
};

TEST_F(CalibrationTest, DetectsEveryFormat) {
  const std::vector<std::pair<std::string, CalibrationFormat>> cases = {
      {"asl/mav0/cam0/sensor.yaml", CalibrationFormat::kEurocCamera},
      {"asl/mav0/imu0/sensor.yaml", CalibrationFormat::kEurocImu},
      {"camchain.yaml", CalibrationFormat::kKalibrCamchain},
      {"kalibr_imu.yaml", CalibrationFormat::kKalibrImu},
      {"ncamera.yaml", CalibrationFormat::kMaplabNCamera},
      {"maplab_imu.yaml", CalibrationFormat::kMaplabImu}};
  for (const auto& [file, format] : cases) {
    core::Expected<CalibrationFormat> detected = DetectCalibrationFormat(dir_.Join(file));
    ASSERT_TRUE(detected.ok()) << detected.status().ToString();
    EXPECT_EQ(*detected, format) << file << " detected as " << CalibrationFormatName(*detected);
  }
  WriteText(dir_.Join("results-imu.yaml"), "imu0:\n  accelerometer_noise_density: 0.01\n");
  EXPECT_EQ(*DetectCalibrationFormat(dir_.Join("results-imu.yaml")), CalibrationFormat::kKalibrImu);
}

// The whole-rig EuRoC file (config/sensors/*.yaml): one file, camera and IMU sections.
constexpr const char* kRigFile = R"(cam0:
  sensor_type: camera
  T_BS: {rows: 4, cols: 4, data: [0, 0, 1, 0.1, -1, 0, 0, 0.05, 0, -1, 0, 0, 0, 0, 0, 1]}
  rate_hz: 20
  resolution: [640, 480]
  camera_model: pinhole
  intrinsics: [400, 401, 320, 240]
  distortion_model: equidistant
  distortion_coefficients: [0.01, -0.002, 0.0, 0.0]
imu0:
  sensor_type: imu
  T_BS: {rows: 4, cols: 4, data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}
  rate_hz: 200
  gyroscope_noise_density: 1.0e-4
  gyroscope_random_walk: 2.0e-5
  accelerometer_noise_density: 2.0e-3
  accelerometer_random_walk: 3.0e-3
)";

TEST_F(CalibrationTest, ReadsTheWholeRigFile) {
  const std::string path = dir_.Join("bench_rig.yaml");
  WriteText(path, kRigFile);
  EXPECT_EQ(*DetectCalibrationFormat(path), CalibrationFormat::kEurocRigFile);
  const core::Expected<sensors::Rig> rig = ReadRigCalibration(path);
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  EXPECT_EQ(rig->label, "bench_rig");
  ASSERT_EQ(rig->cameras.size(), 1u);
  EXPECT_EQ(rig->cameras[0].camera.type(), sensors::CameraModelType::kPinholeEquidistant);
  EXPECT_EQ(rig->cameras[0].camera.width(), 640);
  EXPECT_DOUBLE_EQ(rig->cameras[0].T_I_C.t().x(), 0.1);
  // z of the camera is x of the body.
  EXPECT_NEAR(
      (rig->cameras[0].T_I_C.R() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 0.0,
      1e-12);
  EXPECT_DOUBLE_EQ(rig->imu.rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(rig->imu.noise.accel_random_walk, 3.0e-3);

  const core::Expected<sensors::Rig> twice = ReadRigCalibration(path, dir_.Join("kalibr_imu.yaml"));
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.status().message().find("holds its IMU section"), std::string::npos);

  std::string shifted = kRigFile;
  const std::string identity = "data: [1, 0, 0, 0,";
  shifted.replace(shifted.find(identity), identity.size(), "data: [1, 0, 0, 0.2,");
  WriteText(path, shifted);
  const core::Expected<sensors::Rig> offset = ReadRigCalibration(path);
  ASSERT_FALSE(offset.ok());
  EXPECT_NE(offset.status().message().find("'imu0.T_BS' must be the identity"), std::string::npos)
      << offset.status().message();
}

TEST_F(CalibrationTest, ReadsTheSameRigFromEveryFormat) {
  const std::vector<std::pair<std::string, std::string>> inputs = {
      {"asl", ""},
      {"asl/mav0", ""},
      {"asl/mav0/cam0/sensor.yaml", ""},
      {"camchain.yaml", "kalibr_imu.yaml"},
      {"camchain.yaml", "maplab_imu.yaml"},
      {"ncamera.yaml", "maplab_imu.yaml"},
      {"ncamera.yaml", "asl/mav0/imu0/sensor.yaml"}};
  for (const auto& [camera, imu] : inputs) {
    SCOPED_TRACE(camera + " + " + imu);
    core::Expected<sensors::Rig> rig =
        ReadRigCalibration(dir_.Join(camera), imu.empty() ? "" : dir_.Join(imu));
    ASSERT_TRUE(rig.ok()) << rig.status().ToString();
    testing::ExpectImuNoiseEqual(rig_.imu, rig->imu);
    if (camera == "asl/mav0/cam0/sensor.yaml") {
      ASSERT_EQ(rig->cameras.size(), 1u);
      testing::ExpectCamerasEqual(rig->cameras[0].camera, rig_.cameras[0].camera);
      EXPECT_EQ(rig->time_offset_ns, rig_.time_offset_ns);
    } else {
      testing::ExpectCamerasAndExtrinsicsEqual(rig_, *rig);
    }
  }
}

TEST_F(CalibrationTest, RejectsWhatIsNotARigCalibration) {
  const std::string imu = dir_.Join("maplab_imu.yaml");
  core::Expected<sensors::Rig> as_camera = ReadRigCalibration(imu, imu);
  ASSERT_FALSE(as_camera.ok());
  EXPECT_EQ(as_camera.status().message(),
            imu + ": expected a camera calibration, got a maplab-imu file");

  const std::string camchain = dir_.Join("camchain.yaml");
  core::Expected<sensors::Rig> no_imu = ReadRigCalibration(camchain);
  ASSERT_FALSE(no_imu.ok());
  EXPECT_EQ(no_imu.status().message(),
            camchain + ": a kalibr-camchain file needs an IMU calibration file as well");

  core::Expected<sensors::Rig> camera_as_imu = ReadRigCalibration(camchain, camchain);
  ASSERT_FALSE(camera_as_imu.ok());
  EXPECT_EQ(camera_as_imu.status().message(),
            camchain + ": expected an IMU calibration, got a kalibr-camchain file");

  const std::string unknown = dir_.Join("camera_info.yaml");
  WriteText(unknown, "image_width: 640\nimage_height: 480\ncamera_name: narrow_stereo\n");
  core::Expected<CalibrationFormat> format = DetectCalibrationFormat(unknown);
  ASSERT_FALSE(format.ok());
  EXPECT_EQ(format.status().code(), core::StatusCode::kUnsupported);

  const std::string maplab2 = dir_.Join("sensors.yaml");
  WriteText(maplab2, "sensors:\n  - id: c63aecb41bfdfd6b7e1fac37c7cbe7bf\n    sensor_type: IMU\n");
  format = DetectCalibrationFormat(maplab2);
  ASSERT_FALSE(format.ok());
  EXPECT_EQ(format.status().message(),
            maplab2 +
                ": maplab 2.0 sensor_calibration_file (sensors: [...]) is not supported; "
                "use the 1.x ncamera and imu files");

  const std::string broken = dir_.Join("broken.yaml");
  WriteText(broken, "cam0:\n  intrinsics: [1, 2\n");
  format = DetectCalibrationFormat(broken);
  ASSERT_FALSE(format.ok());
  EXPECT_EQ(format.status().code(), core::StatusCode::kParseError);
  EXPECT_EQ(format.status().message().rfind(broken + ":", 0), 0u) << format.status().message();

  core::Expected<sensors::Rig> not_asl = ReadRigCalibration(dir_.path());
  ASSERT_FALSE(not_asl.ok());
  EXPECT_EQ(not_asl.status().message(),
            dir_.path() + ": not an ASL dataset (no mav0/ folder, and no cam0/ or imu0/ in it)");
}

}  // namespace
}  // namespace longmap::io
