#pragma once

// A sensor rig: one IMU (the body frame I) and N cameras with their extrinsics T_I_C. The time
// offset follows Kalibr's timeshift_cam_imu: t_imu = t_cam + time_offset_ns.

#include <string>
#include <vector>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/sensors/camera.h"
#include "shared/sensors/imu.h"

namespace longmap::sensors {

struct RigCamera {
  std::string label = "cam0";
  Camera camera;
  core::SE3 T_I_C;         // camera frame to IMU/body frame
  double rate_hz = 20.0;   // nominal frame rate
};

struct Rig {
  std::string label = "rig";
  std::vector<RigCamera> cameras;
  ImuCalibration imu;
  core::TimeNs time_offset_ns = 0;

  // At least one camera, unique labels, valid IMU, finite extrinsics.
  core::Status Validate() const;
  // The index of the camera with `label`, or -1.
  int CameraIndex(const std::string& label) const;
};

}  // namespace longmap::sensors
