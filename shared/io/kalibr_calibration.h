#pragma once

// Kalibr's calibration output:
//   camchain (camchain-imucam-*.yaml): cam0:, cam1:, ... each with
//     camera_model: pinhole, intrinsics: [fu, fv, cu, cv],
//     distortion_model: radtan | equidistant | fov | none, distortion_coeffs: [...],
//     resolution: [w, h], T_cam_imu: 4x4 list of rows (IMU into camera: T_C_I),
//     timeshift_cam_imu: s (t_imu = t_cam + shift), optional T_cn_cnm1 (camera n-1 into n),
//     and the extra keys Kalibr writes (rostopic, cam_overlaps).
//   imu (imu.yaml or the results' imu0:): accelerometer_noise_density, accelerometer_random_walk,
//     gyroscope_noise_density, gyroscope_random_walk, update_rate (Hz), rostopic; either at the top
//     level (Kalibr's input) or under imu0: (Kalibr's results, which add T_i_b, model, time_offset).
// A key we do not know is an error, so a typo is never silently dropped. T_cn_cnm1 must agree with
// the T_cam_imu pair (1 mm, 1 mrad). The camchain has no frame rate: cameras get RigCamera's
// default. Kalibr has a time shift per camera; a Rig has one, so cameras must agree to 1 ns.

#include <string>

#include "shared/core/status.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"

namespace longmap::io {

// The cameras and time offset of a camchain; the IMU of the returned rig keeps its defaults.
core::Expected<sensors::Rig> ReadKalibrCamchain(const std::string& path);
core::Expected<sensors::ImuCalibration> ReadKalibrImu(const std::string& path);
// Both files into one rig.
core::Expected<sensors::Rig> ReadKalibrRig(const std::string& camchain_path,
                                           const std::string& imu_path);

// Writes cam0.. in rig order with Kalibr's keys (T_cn_cnm1 from cam1 on, rostopic
// /<label>/image_raw), atomically.
core::Status WriteKalibrCamchain(const std::string& path, const sensors::Rig& rig);
// Writes Kalibr's imu.yaml input layout (top-level keys), atomically.
core::Status WriteKalibrImu(const std::string& path, const sensors::ImuCalibration& imu);

}  // namespace longmap::io
