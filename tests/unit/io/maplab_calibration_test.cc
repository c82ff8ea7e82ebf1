#include "shared/io/maplab_calibration.h"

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

// An ncamera file in the layout of maplab's applications/rovioli/share/ncamera-euroc.yaml.
constexpr const char* kNCameraEuroc = R"(label: "Euroc - original_calibration"
id: 412eab8e4058621f7036b5e765dfe812
cameras:
- camera:
    label: cam0
    id: 54812562fa109c40fe90b29a59dd7798
    line-delay-nanoseconds: 0
    image_height: 480
    image_width: 752
    type: pinhole
    intrinsics:
      cols: 1
      rows: 4
      data: [458.6548807207614, 457.2966964634893, 367.2158039615726, 248.3753406098046]
    distortion:
      type: radial-tangential
      parameters:
        cols: 1
        rows: 4
        data: [-0.28340811217029355, 0.07395907389290132, 0.00019359502856909603,
          1.7618711454538528e-05]
  T_B_C:
    cols: 4
    rows: 4
    data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
      0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
      -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
      0.0, 0.0, 0.0, 1.0]
- camera:
    label: cam1
    id: 54812562fa109c40fe90b29a59dd7723
    line-delay-nanoseconds: 0
    image_height: 480
    image_width: 752
    type: pinhole
    intrinsics:
      cols: 1
      rows: 4
      data: [457.5874266035361, 456.1345303146334, 379.9994465203525, 255.2381853862733]
    distortion:
      type: radial-tangential
      parameters:
        cols: 1
        rows: 4
        data: [-0.2836836534544025, 0.07451284390470006, -0.00010473225863227245,
          -3.555907097125287e-05]
  T_B_C:
    cols: 4
    rows: 4
    data: [0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556,
      0.999598781151, 0.0130119051815, 0.0251588363115, 0.0453689425024,
      -0.0253898008918, 0.0179005838253, 0.999517347078, 0.00786212447038,
      0.0, 0.0, 0.0, 1.0]
)";

// The values of maplab's imu-adis16488.yaml (/work/shared/reference/maplab.md section 5).
constexpr const char* kImuAdis = R"(id: c63aecb41bfdfd6b7e1fac37c7cbe7bf
hardware_id: imu0
sensor_type: IMU
sigmas:
  acc_noise_density: 4e-3
  acc_bias_random_walk_noise_density: 4e-3
  gyro_noise_density: 1e-4
  gyro_bias_random_walk_noise_density: 1e-4
saturation_accel_max_mps2: 150
saturation_gyro_max_radps: 7.5
gravity_magnitude_mps2: 9.81
)";

// A fisheye (FOV) camera as maplab writes the ZR300's: one distortion parameter w.
constexpr const char* kNCameraFisheye = R"(label: zr300
id: 0123456789abcdef0123456789abcdef
cameras:
- camera:
    label: fisheye
    id: 1123456789abcdef0123456789abcdef
    line-delay-nanoseconds: 0
    image_height: 480
    image_width: 640
    type: pinhole
    intrinsics:
      cols: 1
      rows: 4
      data: [255.9, 256.1, 315.4, 247.8]
    distortion:
      type: fisheye
      parameters:
        cols: 1
        rows: 1
        data: [0.925]
  T_B_C:
    cols: 4
    rows: 4
    data: [1, 0, 0, 0.01, 0, 1, 0, 0.02, 0, 0, 1, 0.03, 0, 0, 0, 1]
)";

TEST(MaplabCalibrationTest, ReadsTheEurocNCamera) {
  TempFolder dir;
  WriteText(dir.Join("ncamera.yaml"), kNCameraEuroc);
  core::Expected<sensors::Rig> rig = ReadMaplabNCamera(dir.Join("ncamera.yaml"));
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  EXPECT_EQ(rig->label, "Euroc - original_calibration");
  ASSERT_EQ(rig->cameras.size(), 2u);
  EXPECT_EQ(rig->cameras[0].label, "cam0");
  EXPECT_EQ(rig->cameras[0].camera.type(), sensors::CameraModelType::kPinholeRadtan);
  EXPECT_EQ(rig->cameras[0].camera.width(), 752);
  EXPECT_EQ(rig->cameras[0].camera.height(), 480);
  EXPECT_EQ(rig->cameras[0].camera.params()[0], 458.6548807207614);
  EXPECT_EQ(rig->cameras[0].camera.params()[7], 1.7618711454538528e-05);
  EXPECT_EQ(rig->cameras[1].camera.params()[3], 255.2381853862733);
  EXPECT_NEAR(rig->cameras[1].T_I_C.t().x(), -0.0198435579556, 1e-15);
  EXPECT_NEAR(rig->cameras[1].T_I_C.t().y(), 0.0453689425024, 1e-15);
  EXPECT_NEAR(rig->cameras[1].T_I_C.R()(2, 0), -0.0253898008918, 1e-8);
}

TEST(MaplabCalibrationTest, ReadsTheImuFile) {
  TempFolder dir;
  WriteText(dir.Join("imu.yaml"), kImuAdis);
  core::Expected<sensors::ImuCalibration> imu = ReadMaplabImu(dir.Join("imu.yaml"));
  ASSERT_TRUE(imu.ok()) << imu.status().ToString();
  EXPECT_EQ(imu->label, "imu0");
  EXPECT_EQ(imu->noise.accel_noise_density, 4e-3);
  EXPECT_EQ(imu->noise.accel_random_walk, 4e-3);
  EXPECT_EQ(imu->noise.gyro_noise_density, 1e-4);
  EXPECT_EQ(imu->noise.gyro_random_walk, 1e-4);
  EXPECT_EQ(imu->gravity_mps2, 9.81);
}

TEST(MaplabCalibrationTest, FisheyeIsTheFovModel) {
  TempFolder dir;
  WriteText(dir.Join("ncamera.yaml"), kNCameraFisheye);
  core::Expected<sensors::Rig> rig = ReadMaplabNCamera(dir.Join("ncamera.yaml"));
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  const sensors::Camera& camera = rig->cameras[0].camera;
  EXPECT_EQ(camera.type(), sensors::CameraModelType::kFov);
  EXPECT_EQ(camera.params(), (std::vector<double>{255.9, 256.1, 315.4, 247.8, 0.925}));
  EXPECT_TRUE(longmap::testing::PosesNear(
      rig->cameras[0].T_I_C, core::SE3(Eigen::Quaterniond::Identity(), {0.01, 0.02, 0.03}), 0.0,
      0.0));
}

TEST(MaplabCalibrationTest, RoundTripsEveryCameraModel) {
  TempFolder dir;
  const sensors::Rig rig = testing::MakeTestRig(3);
  ASSERT_TRUE(WriteMaplabNCamera(dir.Join("ncamera.yaml"), rig).ok());
  ASSERT_TRUE(WriteMaplabImu(dir.Join("imu.yaml"), rig.imu).ok());
  core::Expected<sensors::Rig> read =
      ReadMaplabRig(dir.Join("ncamera.yaml"), dir.Join("imu.yaml"));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->label, rig.label);
  testing::ExpectCamerasAndExtrinsicsEqual(rig, *read);
  testing::ExpectImuNoiseEqual(rig.imu, read->imu);
  EXPECT_EQ(read->imu.gravity_mps2, rig.imu.gravity_mps2);
  EXPECT_EQ(read->imu.label, rig.imu.label);
}

TEST(MaplabCalibrationTest, WritingIsDeterministic) {
  TempFolder dir;
  const sensors::Rig rig = testing::MakeTestRig(2);
  ASSERT_TRUE(WriteMaplabNCamera(dir.Join("a.yaml"), rig).ok());
  ASSERT_TRUE(WriteMaplabNCamera(dir.Join("b.yaml"), rig).ok());
  const std::string a = testing::ReadText(dir.Join("a.yaml"));
  EXPECT_EQ(a, testing::ReadText(dir.Join("b.yaml")));
  EXPECT_NE(a.find("label: \"test rig\"\n"), std::string::npos);
}

class MaplabMalformedTest : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(MaplabMalformedTest, IsRejectedWithFileLineAndKey) {
  ExpectMalformedRejected("ncamera.yaml", GetParam(),
                          [](const std::string& path) { return ReadMaplabNCamera(path); });
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MaplabMalformedTest,
    ::testing::Values(
        MalformedCase{"MissingKey", Replace(kNCameraFisheye, "    image_height: 480\n", ""),
                      "5: key 'camera.image_height' is required but missing"},
        MalformedCase{"WrongType", Replace(kNCameraFisheye, "image_width: 640", "image_width: wide"),
                      "9: key 'camera.image_width' must be an integer, got 'wide'"},
        MalformedCase{"BadNumber", Replace(kNCameraFisheye, "[0.925]", "[0.92.5]"),
                      "20: key 'camera.distortion.parameters.data[0]' must be a number, got "
                      "'0.92.5'"},
        MalformedCase{"WrongParameterCount", Replace(kNCameraFisheye, "[0.925]", "[0.925, 0.1]"),
                      "20: key 'camera.distortion.parameters.data' must have rows = 1 numbers, "
                      "got 2"},
        MalformedCase{"UnknownDistortion", Replace(kNCameraFisheye, "type: fisheye", "type: fov"),
                      "16: key 'camera.distortion.type' must be radial-tangential, equidistant, "
                      "fisheye or none, got 'fov'"},
        MalformedCase{"UnknownKey",
                      Replace(kNCameraFisheye, "    type: pinhole\n",
                              "    type: pinhole\n    exposure: 3\n"),
                      "11: key 'camera.exposure' is not a known option"},
        MalformedCase{"MissingExtrinsics",
                      Replace(kNCameraFisheye,
                              "  T_B_C:\n    cols: 4\n    rows: 4\n"
                              "    data: [1, 0, 0, 0.01, 0, 1, 0, 0.02, 0, 0, 1, 0.03, 0, 0, 0, 1]\n",
                              ""),
                      "4: key 'T_B_C' is required but missing"}),
    MalformedCaseName);

TEST(MaplabCalibrationTest, ImuWithAWrongTypeIsRejected) {
  ExpectMalformedRejected(
      "imu.yaml",
      {"WrongType", Replace(kImuAdis, "gyro_noise_density: 1e-4", "gyro_noise_density: {a: 1}"),
       "7: key 'sigmas.gyro_noise_density' must be a number"},
      [](const std::string& path) { return ReadMaplabImu(path); });
}

}  // namespace
}  // namespace longmap::io
