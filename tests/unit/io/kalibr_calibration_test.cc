#include "shared/io/kalibr_calibration.h"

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

// A Kalibr camchain-imucam in Kalibr's output layout, for the EuRoC VI-sensor: T_cam_imu is the
// inverse of EuRoC's cam0/cam1 T_BS (to 12 digits), T_cn_cnm1 their relative pose.
constexpr const char* kCamchain = R"(cam0:
  T_cam_imu:
  - [0.0148655429818, 0.999557249008, -0.0257744366974, 0.0652229095355]
  - [-0.999880929698, 0.0149672133247, 0.00375618835797, -0.0207063854927]
  - [0.00414029679422, 0.025715529948, 0.999660727178, -0.00805460246003]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [1]
  camera_model: pinhole
  distortion_coeffs: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
  distortion_model: radtan
  intrinsics: [458.654, 457.296, 367.215, 248.375]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
  timeshift_cam_imu: 0.0
cam1:
  T_cam_imu:
  - [0.0125552670891, 0.999598781151, -0.0253898008918, -0.0449019806825]
  - [-0.999755099723, 0.0130119051815, 0.0179005838253, -0.0205697712589]
  - [0.0182237714554, 0.0251588363115, 0.999517347078, -0.00863813512603]
  - [0.0, 0.0, 0.0, 1.0]
  T_cn_cnm1:
  - [0.999997256477, 0.00231206719242, 0.000376008102351, -0.110073808127]
  - [-0.00231713572328, 0.999898048507, 0.0140898358467, 0.000399121547014]
  - [-0.000343393120589, -0.0140906684527, 0.999900662638, -0.000853702503351]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [0]
  camera_model: pinhole
  distortion_coeffs: [-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05]
  distortion_model: radtan
  intrinsics: [457.587, 456.134, 379.999, 255.238]
  resolution: [752, 480]
  rostopic: /cam1/image_raw
  timeshift_cam_imu: 0.0
)";

// Kalibr's imu.yaml input example (its wiki), verbatim.
constexpr const char* kKalibrImuInput = R"(#Accelerometers
accelerometer_noise_density: 1.86e-03   #Noise density (continuous-time)
accelerometer_random_walk:   4.33e-04   #Bias random walk

#Gyroscopes
gyroscope_noise_density:     1.87e-04   #Noise density (continuous-time)
gyroscope_random_walk:       2.66e-05   #Bias random walk

rostopic:                    /imu0      #the IMU ROS topic
update_rate:                 200.0      #Hz (for discretization of the values above)
)";

// The imu0 block of Kalibr's results (imu-*.yaml).
constexpr const char* kKalibrImuResult = R"(imu0:
  T_i_b:
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
  accelerometer_noise_density: 0.01
  accelerometer_random_walk: 0.0002
  gyroscope_noise_density: 0.005
  gyroscope_random_walk: 4.0e-06
  model: calibrated
  rostopic: /imu0
  time_offset: 0.0
  update_rate: 200.0
)";

TEST(KalibrCalibrationTest, ReadsAStereoCamchain) {
  TempFolder dir;
  WriteText(dir.Join("camchain.yaml"), kCamchain);
  core::Expected<sensors::Rig> rig = ReadKalibrCamchain(dir.Join("camchain.yaml"));
  ASSERT_TRUE(rig.ok()) << rig.status().ToString();
  ASSERT_EQ(rig->cameras.size(), 2u);
  EXPECT_EQ(rig->cameras[1].label, "cam1");
  EXPECT_EQ(rig->time_offset_ns, 0);
  const std::vector<double> cam1 = {457.587,     456.134,    379.999,     255.238,
                                    -0.28368365, 0.07451284, -0.00010473, -3.55590700e-05};
  EXPECT_EQ(rig->cameras[1].camera.params(), cam1);
  // T_I_C is EuRoC's T_BS: the inverse of T_cam_imu.
  const sensors::RigCamera& cam0 = rig->cameras[0];
  EXPECT_NEAR(cam0.T_I_C.t().x(), -0.0216401454975, 1e-11);
  EXPECT_NEAR(cam0.T_I_C.t().y(), -0.064676986768, 1e-11);
  EXPECT_NEAR(cam0.T_I_C.t().z(), 0.00981073058949, 1e-11);
  EXPECT_NEAR(rig->cameras[1].T_I_C.t().y(), 0.0453689425024, 1e-11);
  EXPECT_NEAR(cam0.T_I_C.R()(0, 1), -0.999880929698, 1e-8);
}

TEST(KalibrCalibrationTest, ReadsImuInputAndResultLayouts) {
  TempFolder dir;
  WriteText(dir.Join("imu.yaml"), kKalibrImuInput);
  WriteText(dir.Join("results-imu.yaml"), kKalibrImuResult);
  core::Expected<sensors::ImuCalibration> input = ReadKalibrImu(dir.Join("imu.yaml"));
  ASSERT_TRUE(input.ok()) << input.status().ToString();
  EXPECT_EQ(input->noise.accel_noise_density, 1.86e-03);
  EXPECT_EQ(input->noise.accel_random_walk, 4.33e-04);
  EXPECT_EQ(input->noise.gyro_noise_density, 1.87e-04);
  EXPECT_EQ(input->noise.gyro_random_walk, 2.66e-05);
  EXPECT_EQ(input->rate_hz, 200.0);
  core::Expected<sensors::ImuCalibration> result = ReadKalibrImu(dir.Join("results-imu.yaml"));
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_EQ(result->noise.gyro_random_walk, 4.0e-06);
  EXPECT_EQ(result->noise.accel_noise_density, 0.01);
}

TEST(KalibrCalibrationTest, RoundTripsEveryCameraModelAndTheTimeOffset) {
  TempFolder dir;
  const sensors::Rig rig = testing::MakeTestRig(3);
  ASSERT_TRUE(WriteKalibrCamchain(dir.Join("camchain.yaml"), rig).ok());
  ASSERT_TRUE(WriteKalibrImu(dir.Join("imu.yaml"), rig.imu).ok());
  core::Expected<sensors::Rig> read =
      ReadKalibrRig(dir.Join("camchain.yaml"), dir.Join("imu.yaml"));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  testing::ExpectCamerasAndExtrinsicsEqual(rig, *read);
  testing::ExpectImuNoiseEqual(rig.imu, read->imu);
  EXPECT_EQ(read->imu.rate_hz, rig.imu.rate_hz);
  EXPECT_EQ(read->time_offset_ns, rig.time_offset_ns);
}

TEST(KalibrCalibrationTest, WritesKalibrsLayout) {
  TempFolder dir;
  sensors::Rig rig;
  rig.time_offset_ns = 2500000;  // 2.5 ms
  rig.cameras.push_back(sensors::RigCamera{
      "cam0",
      testing::MakeCamera(sensors::CameraModelType::kFov, 640, 480, {260.1, 260.2, 320.5, 240.5, 0.92}),
      core::SE3(Eigen::Quaterniond::Identity(), {0.1, 0.0, 0.0})});
  ASSERT_TRUE(WriteKalibrCamchain(dir.Join("camchain.yaml"), rig).ok());
  EXPECT_EQ(testing::ReadText(dir.Join("camchain.yaml")), R"(cam0:
  T_cam_imu:
  - [1.0, 0.0, 0.0, -0.1]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
  camera_model: pinhole
  distortion_coeffs: [0.92]
  distortion_model: fov
  intrinsics: [260.1, 260.2, 320.5, 240.5]
  resolution: [640, 480]
  rostopic: /cam0/image_raw
  timeshift_cam_imu: 0.0025
)");
}

TEST(KalibrCalibrationTest, RejectsAnInconsistentChain) {
  TempFolder dir;
  const std::string path = dir.Join("camchain.yaml");
  WriteText(path, Replace(kCamchain, "-0.110073808127]", "-0.120073808127]"));
  core::Expected<sensors::Rig> rig = ReadKalibrCamchain(path);
  ASSERT_FALSE(rig.ok());
  EXPECT_EQ(rig.status().message(),
            path + ":22: key 'cam1.T_cn_cnm1' disagrees with T_cam_imu of cam0 and cam1 by "
                   "0.01 m and 1.42e-14 rad");
}

TEST(KalibrCalibrationTest, RejectsDifferentTimeShifts) {
  TempFolder dir;
  const std::string path = dir.Join("camchain.yaml");
  WriteText(path, Replace(kCamchain, "/cam1/image_raw\n  timeshift_cam_imu: 0.0",
                          "/cam1/image_raw\n  timeshift_cam_imu: 0.001"));
  core::Expected<sensors::Rig> rig = ReadKalibrCamchain(path);
  ASSERT_FALSE(rig.ok());
  EXPECT_EQ(rig.status().message(),
            path + ":33: key 'cam1.timeshift_cam_imu' is 0.001 s but cam0 has 0 s; a rig has "
                   "one camera-IMU time offset");
}

class KalibrMalformedTest : public ::testing::TestWithParam<MalformedCase> {};

TEST_P(KalibrMalformedTest, IsRejectedWithFileLineAndKey) {
  ExpectMalformedRejected("camchain.yaml", GetParam(),
                          [](const std::string& path) { return ReadKalibrCamchain(path); });
}

INSTANTIATE_TEST_SUITE_P(
    Cases, KalibrMalformedTest,
    ::testing::Values(
        MalformedCase{"MissingKey",
                      Replace(kCamchain, "  intrinsics: [457.587, 456.134, 379.999, 255.238]\n",
                              ""),
                      "16: key 'cam1.intrinsics' is required but missing"},
        MalformedCase{"WrongType",
                      Replace(kCamchain, "distortion_model: radtan", "distortion_model: [radtan]"),
                      "10: key 'cam0.distortion_model' must be a string"},
        MalformedCase{"BadNumber",
                      Replace(kCamchain, "0.0652229095355]", "0.06522290953.55]"),
                      "3: key 'cam0.T_cam_imu[0][3]' must be a number, got '0.06522290953.55'"},
        MalformedCase{"MisspeltKey",
                      Replace(kCamchain, "distortion_coeffs: [-0.28368365",
                              "distortion_coefs: [-0.28368365"),
                      "16: key 'cam1.distortion_coeffs' is required but missing"},
        MalformedCase{"ShortMatrix",
                      Replace(kCamchain, "  - [0.0, 0.0, 0.0, 1.0]\n  cam_overlaps: [1]",
                              "  cam_overlaps: [1]"),
                      "3: key 'cam0.T_cam_imu' must be a 4x4 matrix given as 4 rows of 4 numbers"},
        MalformedCase{"UnsupportedModel",
                      Replace(kCamchain, "camera_model: pinhole", "camera_model: omni"),
                      "8: key 'cam0.camera_model' must be 'pinhole' (omni, eucm and ds are not "
                      "supported), got 'omni'"},
        MalformedCase{"NoCameras", "imu0: {}\n",
                      "1: key 'cam0' is required but missing"}),
    MalformedCaseName);

TEST(KalibrCalibrationTest, ImuWithAMissingKeyIsRejected) {
  ExpectMalformedRejected(
      "imu.yaml",
      {"MissingKey", Replace(kKalibrImuResult, "  gyroscope_random_walk: 4.0e-06\n", ""),
       "2: key 'imu0.gyroscope_random_walk' is required but missing"},
      [](const std::string& path) { return ReadKalibrImu(path); });
}

}  // namespace
}  // namespace longmap::io
