#include "shared/io/calibration.h"

#include <filesystem>

#include "shared/core/yaml_options.h"
#include "shared/io/euroc_calibration.h"
#include "shared/io/euroc_rig_file.h"
#include "shared/io/kalibr_calibration.h"
#include "shared/io/maplab_calibration.h"

namespace longmap::io {
namespace {

namespace fs = std::filesystem;

bool IsMap(const YAML::Node& node, const char* key) {
  return node[key].IsDefined() && node[key].IsMap();
}

core::Expected<sensors::Rig> ReadEurocCameraRig(const std::string& camera_path,
                                                const std::string& imu_path) {
  LONGMAP_ASSIGN_OR_RETURN(EurocCameraYaml camera, ReadEurocCameraYaml(camera_path));
  sensors::Rig rig;
  // The body frame of a EuRoC file is the IMU's only when the IMU file says so (its T_BS).
  core::SE3 T_B_I;
  bool euroc_imu = imu_path.empty();
  if (!euroc_imu) {
    LONGMAP_ASSIGN_OR_RETURN(const CalibrationFormat format, DetectCalibrationFormat(imu_path));
    euroc_imu = format == CalibrationFormat::kEurocImu;
  }
  if (euroc_imu) {
    const std::string path =
        imu_path.empty()
            ? (fs::path(camera_path).parent_path().parent_path() / "imu0" / "sensor.yaml").string()
            : imu_path;
    LONGMAP_ASSIGN_OR_RETURN(EurocImuYaml imu, ReadEurocImuYaml(path));
    rig.imu = imu.imu;
    T_B_I = imu.T_B_S;
  } else {
    LONGMAP_ASSIGN_OR_RETURN(rig.imu, ReadImuCalibration(imu_path));
  }
  const std::string folder = fs::path(camera_path).parent_path().filename().string();
  const std::string label = folder.rfind("cam", 0) == 0 ? folder : "cam0";
  rig.time_offset_ns = camera.time_offset_ns;
  rig.cameras.push_back(sensors::RigCamera{label, std::move(camera.camera),
                                           T_B_I.Inverse() * camera.T_B_S, camera.rate_hz});
  const core::Status valid = rig.Validate();
  if (!valid.ok()) return valid.WithContext(camera_path);
  return rig;
}

}  // namespace

const char* CalibrationFormatName(CalibrationFormat format) {
  switch (format) {
    case CalibrationFormat::kEurocCamera:
      return "euroc-camera";
    case CalibrationFormat::kEurocImu:
      return "euroc-imu";
    case CalibrationFormat::kKalibrCamchain:
      return "kalibr-camchain";
    case CalibrationFormat::kKalibrImu:
      return "kalibr-imu";
    case CalibrationFormat::kMaplabNCamera:
      return "maplab-ncamera";
    case CalibrationFormat::kMaplabImu:
      return "maplab-imu";
    case CalibrationFormat::kEurocRigFile:
      return "euroc-rig-file";
  }
  return "unknown";
}

core::Expected<CalibrationFormat> DetectCalibrationFormat(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const YAML::Node root, core::LoadYamlFile(path));
  if (!root.IsMap()) {
    return core::ParseError(path + ": a calibration file must be a yaml map of keys");
  }
  try {
    const YAML::Node sensor_type = root["sensor_type"];
    if (sensor_type.IsDefined() && sensor_type.IsScalar()) {
      const std::string type = sensor_type.Scalar();
      if (type == "camera") return CalibrationFormat::kEurocCamera;
      if (type == "imu") return CalibrationFormat::kEurocImu;
      if (type == "IMU" && root["sigmas"].IsDefined()) return CalibrationFormat::kMaplabImu;
    }
    if (root["sigmas"].IsDefined()) return CalibrationFormat::kMaplabImu;
    if (root["cameras"].IsDefined()) return CalibrationFormat::kMaplabNCamera;
    // Kalibr's cam0 has T_cam_imu and no sensor_type; the whole-rig EuRoC file has both sections
    // with EuRoC's sensor_type keys.
    if (IsMap(root, "cam0") && IsMap(root, "imu0") && root["cam0"]["sensor_type"].IsDefined()) {
      return CalibrationFormat::kEurocRigFile;
    }
    if (IsMap(root, "cam0")) return CalibrationFormat::kKalibrCamchain;
    if (IsMap(root, "imu0") || root["accelerometer_noise_density"].IsDefined()) {
      return CalibrationFormat::kKalibrImu;
    }
    if (root["sensors"].IsDefined()) {
      return core::Unsupported(path +
                               ": maplab 2.0 sensor_calibration_file (sensors: [...]) is "
                               "not supported; use the 1.x ncamera and imu files");
    }
  } catch (const YAML::Exception& e) {
    return core::ParseError(path + ": " + e.what());
  }
  return core::Unsupported(path +
                           ": not a calibration file we know (EuRoC sensor.yaml, Kalibr camchain "
                           "or imu yaml, maplab ncamera or imu yaml)");
}

core::Expected<sensors::ImuCalibration> ReadImuCalibration(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const CalibrationFormat format, DetectCalibrationFormat(path));
  switch (format) {
    case CalibrationFormat::kEurocImu: {
      LONGMAP_ASSIGN_OR_RETURN(EurocImuYaml imu, ReadEurocImuYaml(path));
      return imu.imu;
    }
    case CalibrationFormat::kKalibrImu:
      return ReadKalibrImu(path);
    case CalibrationFormat::kMaplabImu:
      return ReadMaplabImu(path);
    default:
      return core::InvalidArgument(path + ": expected an IMU calibration, got a " +
                                   CalibrationFormatName(format) + " file");
  }
}

core::Expected<sensors::Rig> ReadRigCalibration(const std::string& camera_path,
                                                const std::string& imu_path) {
  std::error_code ec;
  if (fs::is_directory(camera_path, ec)) {
    if (!imu_path.empty()) {
      return core::InvalidArgument(camera_path +
                                   ": an ASL folder carries its IMU calibration "
                                   "(imu0/sensor.yaml); got the IMU file " +
                                   imu_path + " as well");
    }
    LONGMAP_ASSIGN_OR_RETURN(const std::string mav0, ResolveMav0Folder(camera_path));
    return ReadEurocRig(mav0);
  }
  LONGMAP_ASSIGN_OR_RETURN(const CalibrationFormat format, DetectCalibrationFormat(camera_path));
  if (format == CalibrationFormat::kEurocCamera) return ReadEurocCameraRig(camera_path, imu_path);
  if (format == CalibrationFormat::kEurocRigFile) {
    if (!imu_path.empty()) {
      return core::InvalidArgument(camera_path +
                                   ": holds its IMU section (imu0:); got the IMU file " + imu_path +
                                   " as well");
    }
    return ReadEurocRigFile(camera_path);
  }
  if (format != CalibrationFormat::kKalibrCamchain && format != CalibrationFormat::kMaplabNCamera) {
    return core::InvalidArgument(camera_path + ": expected a camera calibration, got a " +
                                 CalibrationFormatName(format) + " file");
  }
  if (imu_path.empty()) {
    return core::InvalidArgument(camera_path + ": a " + CalibrationFormatName(format) +
                                 " file needs an IMU calibration file as well");
  }
  LONGMAP_ASSIGN_OR_RETURN(sensors::Rig rig, format == CalibrationFormat::kKalibrCamchain
                                                 ? ReadKalibrCamchain(camera_path)
                                                 : ReadMaplabNCamera(camera_path));
  LONGMAP_ASSIGN_OR_RETURN(rig.imu, ReadImuCalibration(imu_path));
  const core::Status valid = rig.Validate();
  if (!valid.ok()) return valid.WithContext(camera_path);
  return rig;
}

}  // namespace longmap::io
