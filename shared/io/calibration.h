#pragma once

// One entry point for rig calibrations in any of the formats we read (euroc_calibration.h,
// kalibr_calibration.h, maplab_calibration.h): the format is recognised from the file's keys.

#include <string>

#include "shared/core/status.h"
#include "shared/sensors/imu.h"
#include "shared/sensors/rig.h"

namespace longmap::io {

enum class CalibrationFormat {
  kEurocCamera,     // mav0/camN/sensor.yaml (sensor_type: camera)
  kEurocImu,        // mav0/imu0/sensor.yaml (sensor_type: imu)
  kKalibrCamchain,  // cam0: {T_cam_imu, intrinsics, ...}
  kKalibrImu,       // accelerometer_noise_density ... at the top level or under imu0:
  kMaplabNCamera,   // label, id, cameras: [- camera: ..., T_B_C: ...]
  kMaplabImu,       // sigmas: {acc_noise_density, ...}
  kEurocRigFile,    // cam0: {sensor_type: camera, ...}, imu0: {sensor_type: imu, ...} (euroc_rig_file.h)
};

// "euroc-camera", "euroc-imu", "kalibr-camchain", "kalibr-imu", "maplab-ncamera", "maplab-imu",
// "euroc-rig-file".
const char* CalibrationFormatName(CalibrationFormat format);

// Recognises the format of a yaml file from its keys; a maplab 2.0 sensors: list is reported as
// unsupported, anything else as "not a calibration file we know".
core::Expected<CalibrationFormat> DetectCalibrationFormat(const std::string& path);

// Reads a rig. `camera_path` is an ASL/EuRoC folder (the one holding mav0/, or mav0/ itself), a
// EuRoC camera sensor.yaml, a whole-rig EuRoC file (config/sensors/*.yaml), a Kalibr camchain or a
// maplab ncamera file. `imu_path` is an IMU file
// of any of the three formats; it may be empty for an ASL folder (imu0/sensor.yaml) and for a
// EuRoC camera file (its sibling ../imu0/sensor.yaml), and is required otherwise.
core::Expected<sensors::Rig> ReadRigCalibration(const std::string& camera_path,
                                                const std::string& imu_path = "");

// Reads an IMU file of any of the three formats.
core::Expected<sensors::ImuCalibration> ReadImuCalibration(const std::string& path);

}  // namespace longmap::io
