#pragma once

// maplab 1.x calibration files (ROVIOLI's --ncamera_calibration and --imu_parameters_maplab):
//   ncamera: label, id, cameras: - camera: {label, id, line-delay-nanoseconds, image_height,
//     image_width, type: pinhole, intrinsics: {rows: 4, cols: 1, data: [fu, fv, cu, cv]},
//     distortion: {type: radial-tangential | equidistant | fisheye | none,
//     parameters: {rows: N, cols: 1, data: [...]}}}
//     T_B_C: {rows: 4, cols: 4, data: [16 row-major]}   (camera in the IMU/body frame = T_I_C)
//   imu: id, hardware_id, sensor_type: IMU, sigmas: {acc_noise_density,
//     acc_bias_random_walk_noise_density, gyro_noise_density, gyro_bias_random_walk_noise_density},
//     saturation_accel_max_mps2, saturation_gyro_max_radps, gravity_magnitude_mps2.
// maplab's "fisheye" distortion is the FOV model with the one parameter w. The 2.0 single-file
// format (sensors: [...]) is not read. Keys outside these lists are errors. Rolling shutter
// (non-zero line delay) is not modelled: such a file is read with a warning. maplab stores no
// frame rate (cameras get RigCamera's default) and no IMU rate (ImuCalibration's default).

#include <string>

#include "shared/core/status.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"

namespace longmap::io {

// The rig label and cameras of an ncamera file; the IMU keeps its defaults.
core::Expected<sensors::Rig> ReadMaplabNCamera(const std::string& path);
core::Expected<sensors::ImuCalibration> ReadMaplabImu(const std::string& path);
core::Expected<sensors::Rig> ReadMaplabRig(const std::string& ncamera_path,
                                           const std::string& imu_path);

// Writes the rig's cameras; ids are 32 hex digits derived from the labels, so the output is
// deterministic. Atomic.
core::Status WriteMaplabNCamera(const std::string& path, const sensors::Rig& rig);
core::Status WriteMaplabImu(const std::string& path, const sensors::ImuCalibration& imu);

}  // namespace longmap::io
