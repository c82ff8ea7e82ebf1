#include "shared/sensors/rig.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "tests/unit/sensors/test_cameras.h"

namespace longmap::sensors {
namespace {

// EuRoC MAV cam0 T_BS (body = IMU), from mav0/cam0/sensor.yaml.
core::SE3 EurocTIC0() {
  Eigen::Matrix4d T;
  T << 0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,  //
      0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,       //
      -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,   //
      0.0, 0.0, 0.0, 1.0;
  return core::SE3::FromMatrix(T);
}

Rig EurocStereoRig() {
  Rig rig;
  rig.label = "euroc";
  rig.cameras.push_back(
      RigCamera{.label = "cam0", .camera = testing::EurocCam0(), .T_I_C = EurocTIC0()});
  rig.cameras.push_back(RigCamera{
      .label = "cam1",
      .camera = testing::EurocCam0(),
      .T_I_C = EurocTIC0() * core::SE3(Eigen::Quaterniond::Identity(), {0.11, 0.0, 0.0})});
  return rig;
}

TEST(Rig, EurocRigIsValidAndFindsItsCameras) {
  const Rig rig = EurocStereoRig();
  EXPECT_TRUE(rig.Validate().ok()) << rig.Validate().message();
  EXPECT_EQ(rig.CameraIndex("cam0"), 0);
  EXPECT_EQ(rig.CameraIndex("cam1"), 1);
  EXPECT_EQ(rig.CameraIndex("cam2"), -1);
  EXPECT_EQ(rig.CameraIndex(""), -1);
}

TEST(Rig, RejectsBadRigsWithTheExactMessage) {
  Rig rig = EurocStereoRig();
  rig.cameras.clear();
  EXPECT_EQ(rig.Validate().message(), "rig 'euroc': no cameras: expected at least one");

  rig = EurocStereoRig();
  rig.label = "";
  EXPECT_EQ(rig.Validate().message(), "rig: label is empty");

  rig = EurocStereoRig();
  rig.cameras[1].label = "cam0";
  EXPECT_EQ(rig.Validate().message(),
            "rig 'euroc': camera 1: label 'cam0' is already used by camera 0");

  rig = EurocStereoRig();
  rig.cameras[0].label = "";
  EXPECT_EQ(rig.Validate().message(), "rig 'euroc': camera 0: label is empty");

  rig = EurocStereoRig();
  rig.cameras[1].rate_hz = 0.0;
  EXPECT_EQ(rig.Validate().message(),
            "rig 'euroc': camera 'cam1': rate_hz = 0: expected a finite number > 0");

  rig = EurocStereoRig();
  rig.cameras[0].T_I_C =
      core::SE3(Eigen::Quaterniond::Identity(),
                Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0.0, 1.5));
  EXPECT_EQ(rig.Validate().message(),
            "rig 'euroc': camera 'cam0': T_I_C translation (nan, 0, 1.5) is not finite");

  rig = EurocStereoRig();
  rig.cameras[1].T_I_C =
      core::SE3(Eigen::Quaterniond(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0, 0.0),
                Eigen::Vector3d::Zero());
  EXPECT_EQ(rig.Validate().message(),
            "rig 'euroc': camera 'cam1': T_I_C rotation (quaternion w x y z = nan 0 0 0) "
            "is not a proper rotation");

  rig = EurocStereoRig();
  rig.cameras[0].T_I_C = core::SE3(Eigen::Quaterniond(0.0, 0.0, 0.0, 0.0), Eigen::Vector3d::Zero());
  EXPECT_EQ(rig.Validate().message(),
            "rig 'euroc': camera 'cam0': T_I_C rotation (quaternion w x y z = 0 0 0 0) is not a "
            "proper rotation");

  rig = EurocStereoRig();
  rig.imu.rate_hz = -200.0;
  EXPECT_EQ(rig.Validate().message(),
            "rig 'euroc': imu 'imu0': rate_hz = -200: expected a finite number > 0");
  EXPECT_EQ(rig.Validate().code(), core::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace longmap::sensors
