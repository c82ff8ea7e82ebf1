#pragma once

// EuRoC / ASL sensor.yaml, one file per sensor (mav0/cam0/sensor.yaml, mav0/imu0/sensor.yaml):
//
//   sensor_type: camera                      sensor_type: imu
//   comment: ...                             comment: ...
//   T_BS: {cols: 4, rows: 4, data: [16]}     T_BS: {cols: 4, rows: 4, data: [16]}
//   rate_hz: 20                              rate_hz: 200
//   resolution: [752, 480]                   gyroscope_noise_density: 1.6968e-04
//   camera_model: pinhole                    gyroscope_random_walk: 1.9393e-05
//   intrinsics: [fu, fv, cu, cv]             accelerometer_noise_density: 2.0e-3
//   distortion_model: radial-tangential      accelerometer_random_walk: 3.0e-3
//   distortion_coefficients: [k1, k2, p1, p2]
//
// T_BS is the sensor S in the body frame B (row-major), so T_I_C = T_B_imu^-1 * T_B_cam; EuRoC's
// IMU T_BS is the identity. distortion_model is radial-tangential, equidistant or fov ([w]).
// EuRoC has no time offset: we add Kalibr's `timeshift_cam_imu` (s, t_imu = t_cam + shift) to a
// camera file only when it is non-zero, so a zero-offset file has exactly EuRoC's keys and layout.
// The format is small and fixed, so any other key is an error (a misspelt key is never ignored).
// Camera and IMU labels are the folder names (cam0, imu0); EuRoC stores no gravity (default).

#include <string>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/sensors/camera.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"

namespace longmap::io {

struct EurocCameraYaml {
  sensors::Camera camera;
  core::SE3 T_B_S;                  // camera in the body frame
  double rate_hz = 20.0;
  core::TimeNs time_offset_ns = 0;  // from timeshift_cam_imu when present
};

struct EurocImuYaml {
  sensors::ImuCalibration imu;  // label "imu0"; set it from the folder name if it differs
  core::SE3 T_B_S;              // IMU in the body frame (identity in EuRoC)
};

core::Expected<EurocCameraYaml> ReadEurocCameraYaml(const std::string& path);
core::Expected<EurocImuYaml> ReadEurocImuYaml(const std::string& path);

// Writes the camera with T_BS = T_I_C (the body frame is the IMU), atomically.
core::Status WriteEurocCameraYaml(const std::string& path, const sensors::RigCamera& camera,
                                  core::TimeNs time_offset_ns);
// Writes the IMU with T_BS = identity, atomically.
core::Status WriteEurocImuYaml(const std::string& path, const sensors::ImuCalibration& imu);

// The mav0/ folder of an ASL dataset: `root` itself when it holds cam0/ or imu0/, else root/mav0.
// NotFound names `root` when neither exists.
core::Expected<std::string> ResolveMav0Folder(const std::string& root);

// The rig of an ASL folder `mav0_dir`: cam0/sensor.yaml (required), cam1, cam2, ... while present,
// and imu0/sensor.yaml. Cameras must agree on the time offset.
core::Expected<sensors::Rig> ReadEurocRig(const std::string& mav0_dir);
// Writes cam<i>/sensor.yaml for every camera and imu0/sensor.yaml, creating the folders.
core::Status WriteEurocRig(const std::string& mav0_dir, const sensors::Rig& rig);

}  // namespace longmap::io
