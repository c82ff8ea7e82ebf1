#pragma once

// A whole rig in one yaml file, EuRoC sensor.yaml sections side by side: the form of
// config/sensors/*.yaml (sim, euroc, zr300, tango), so that one file names a rig for
// `--calib`, for the replay source config and for the simulator.
//
//   cam0: {sensor_type: camera, comment, T_BS: {rows: 4, cols: 4, data: [...]}, rate_hz,
//          resolution: [w, h], camera_model: pinhole, intrinsics: [fu, fv, cu, cv],
//          distortion_model: radial-tangential | equidistant | fov, distortion_coefficients}
//   cam1: ... cam3: {...}   (optional)
//   imu0: {sensor_type: imu, comment, T_BS: identity, rate_hz, gyroscope_noise_density,
//          gyroscope_random_walk, accelerometer_noise_density, accelerometer_random_walk}
//
// Unknown keys are errors. T_BS of the IMU must be the identity: the body frame is the IMU's.

#include <string>

#include "shared/core/status.h"
#include "shared/sensors/rig.h"

namespace longmap::io {

// The rig's label is the file's stem ("sim" for config/sensors/sim.yaml).
core::Expected<sensors::Rig> ReadEurocRigFile(const std::string& path);

}  // namespace longmap::io
