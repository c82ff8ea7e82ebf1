#include "shared/io/euroc_calibration.h"

#include <cmath>
#include <filesystem>
#include <vector>

#include "shared/core/atomic_file.h"
#include "shared/core/yaml_options.h"
#include "shared/io/calibration_yaml.h"

namespace longmap::io {
namespace {

namespace fs = std::filesystem;

// EuRoC writes integral rates as integers (rate_hz: 20); readers that ask for an int need that.
std::string RateText(double rate_hz) {
  if (rate_hz == std::floor(rate_hz) && std::abs(rate_hz) < 1e9) {
    return std::to_string(static_cast<int64_t>(rate_hz));
  }
  return internal::YamlDouble(rate_hz);
}

std::string KeyWhere(const std::string& path, const YAML::Node& root, const std::string& key) {
  return internal::Where(path, root[key]) + ": key '" + key + "'";
}

}  // namespace

core::Expected<EurocCameraYaml> ReadEurocCameraYaml(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const YAML::Node root, core::LoadYamlFile(path));
  core::YamlOptionsReader reader(root, path);
  std::string sensor_type;
  std::string camera_model;
  std::string distortion_model;
  double rate_hz = 0.0;
  std::vector<int> resolution;
  std::vector<double> intrinsics;
  std::vector<double> coefficients;
  double timeshift_s = 0.0;
  reader.ReadRequired("sensor_type", &sensor_type);
  internal::TolerateKeys(reader, {"comment"});
  const std::vector<double> T_BS = internal::ReadRowsColsData(reader, "T_BS", 4, 4);
  reader.ReadRequired("rate_hz", &rate_hz);
  reader.ReadRequired("resolution", &resolution);
  reader.ReadRequired("camera_model", &camera_model);
  reader.ReadRequired("intrinsics", &intrinsics);
  reader.ReadRequired("distortion_model", &distortion_model);
  reader.ReadRequired("distortion_coefficients", &coefficients);
  reader.Read("timeshift_cam_imu", &timeshift_s);

  if (reader.Has("sensor_type") && sensor_type != "camera") {
    reader.Fail("sensor_type", "must be 'camera', got '" + sensor_type + "'");
  }
  if (reader.Has("rate_hz") && !(rate_hz > 0.0 && std::isfinite(rate_hz))) {
    reader.Fail("rate_hz", "must be a positive number, got " + core::FormatDouble(rate_hz));
  }
  if (reader.Has("resolution") && resolution.size() != 2) {
    reader.Fail("resolution",
                "must be [width, height], got " + std::to_string(resolution.size()) + " numbers");
  }
  if (reader.Has("camera_model") && camera_model != "pinhole") {
    reader.Fail("camera_model", "must be 'pinhole', got '" + camera_model + "'");
  }
  if (reader.Has("intrinsics") && intrinsics.size() != 4) {
    reader.Fail("intrinsics",
                "must be [fu, fv, cu, cv], got " + std::to_string(intrinsics.size()) + " numbers");
  }
  sensors::CameraModelType type = sensors::CameraModelType::kPinholeRadtan;
  size_t num_coefficients = 4;
  if (distortion_model == "radial-tangential") {
    type = sensors::CameraModelType::kPinholeRadtan;
  } else if (distortion_model == "equidistant") {
    type = sensors::CameraModelType::kPinholeEquidistant;
  } else if (distortion_model == "fov") {
    type = sensors::CameraModelType::kFov;
    num_coefficients = 1;
  } else if (reader.Has("distortion_model")) {
    reader.Fail("distortion_model",
                "must be radial-tangential, equidistant or fov, got '" + distortion_model + "'");
  }
  if (reader.Has("distortion_coefficients") && coefficients.size() != num_coefficients) {
    reader.Fail("distortion_coefficients", "must have " + std::to_string(num_coefficients) +
                                               " numbers for " + distortion_model + ", got " +
                                               std::to_string(coefficients.size()));
  }
  LONGMAP_RETURN_IF_ERROR(reader.Finish());

  LONGMAP_ASSIGN_OR_RETURN(
      const core::SE3 T_B_S,
      internal::PoseFromRowMajor(T_BS, internal::Where(path, root["T_BS"]), "T_BS"));
  std::vector<double> params = intrinsics;
  params.insert(params.end(), coefficients.begin(), coefficients.end());
  LONGMAP_ASSIGN_OR_RETURN(
      sensors::Camera camera,
      internal::CreateCamera(type, resolution[0], resolution[1], std::move(params),
                             KeyWhere(path, root, "intrinsics")));
  return EurocCameraYaml{std::move(camera), T_B_S, rate_hz, core::SecondsToNs(timeshift_s)};
}

core::Expected<EurocImuYaml> ReadEurocImuYaml(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const YAML::Node root, core::LoadYamlFile(path));
  core::YamlOptionsReader reader(root, path);
  std::string sensor_type;
  EurocImuYaml out;
  reader.ReadRequired("sensor_type", &sensor_type);
  internal::TolerateKeys(reader, {"comment"});
  const std::vector<double> T_BS = internal::ReadRowsColsData(reader, "T_BS", 4, 4);
  reader.ReadRequired("rate_hz", &out.imu.rate_hz);
  reader.ReadRequired("gyroscope_noise_density", &out.imu.noise.gyro_noise_density);
  reader.ReadRequired("gyroscope_random_walk", &out.imu.noise.gyro_random_walk);
  reader.ReadRequired("accelerometer_noise_density", &out.imu.noise.accel_noise_density);
  reader.ReadRequired("accelerometer_random_walk", &out.imu.noise.accel_random_walk);
  if (reader.Has("sensor_type") && sensor_type != "imu") {
    reader.Fail("sensor_type", "must be 'imu', got '" + sensor_type + "'");
  }
  LONGMAP_RETURN_IF_ERROR(reader.Finish());
  LONGMAP_ASSIGN_OR_RETURN(
      out.T_B_S, internal::PoseFromRowMajor(T_BS, internal::Where(path, root["T_BS"]), "T_BS"));
  const core::Status valid = out.imu.Validate();
  if (!valid.ok()) return valid.WithContext(path);
  return out;
}

core::Status WriteEurocCameraYaml(const std::string& path, const sensors::RigCamera& camera,
                                  core::TimeNs time_offset_ns) {
  const sensors::Camera& model = camera.camera;
  const std::vector<double>& params = model.params();
  const char* distortion_model = "radial-tangential";
  switch (model.type()) {
    case sensors::CameraModelType::kPinholeRadtan:
      distortion_model = "radial-tangential";
      break;
    case sensors::CameraModelType::kPinholeEquidistant:
      distortion_model = "equidistant";
      break;
    case sensors::CameraModelType::kFov:
      distortion_model = "fov";
      break;
  }
  std::string text;
  text += "# General sensor definitions.\n";
  text += "sensor_type: camera\n";
  text += "comment: " + internal::YamlString(camera.label) + "\n";
  text += "\n# Sensor extrinsics wrt. the body-frame.\n";
  text += "T_BS:\n  cols: 4\n  rows: 4\n";
  text += "  data: " + internal::YamlMatrix4Data(camera.T_I_C.Matrix(), 9) + "\n";
  text += "\n# Camera specific definitions.\n";
  text += "rate_hz: " + RateText(camera.rate_hz) + "\n";
  text += "resolution: [" + std::to_string(model.width()) + ", " + std::to_string(model.height()) +
          "]\n";
  text += "camera_model: pinhole\n";
  text += "intrinsics: " + internal::YamlDoubleList({params.begin(), params.begin() + 4}) +
          " #fu, fv, cu, cv\n";
  text += std::string("distortion_model: ") + distortion_model + "\n";
  text +=
      "distortion_coefficients: " + internal::YamlDoubleList({params.begin() + 4, params.end()}) +
      "\n";
  if (time_offset_ns != 0) {
    text += "\n# longmap: camera-IMU time offset in seconds, t_imu = t_cam + shift (Kalibr).\n";
    text += "timeshift_cam_imu: " + internal::YamlDouble(core::NsToSeconds(time_offset_ns)) + "\n";
  }
  return core::WriteFileAtomically(path, text);
}

core::Status WriteEurocImuYaml(const std::string& path, const sensors::ImuCalibration& imu) {
  std::string text;
  text += "# General sensor definitions.\n";
  text += "sensor_type: imu\n";
  text += "comment: " + internal::YamlString(imu.label) + "\n";
  text += "\n# Sensor extrinsics wrt. the body-frame.\n";
  text += "T_BS:\n  cols: 4\n  rows: 4\n";
  text += "  data: " + internal::YamlMatrix4Data(Eigen::Matrix4d::Identity(), 9) + "\n";
  text += "rate_hz: " + RateText(imu.rate_hz) + "\n";
  text += "\n# inertial sensor noise model parameters (static)\n";
  text += "gyroscope_noise_density: " + internal::YamlDouble(imu.noise.gyro_noise_density) +
          "     # [ rad / s / sqrt(Hz) ]   ( gyro \"white noise\" )\n";
  text += "gyroscope_random_walk: " + internal::YamlDouble(imu.noise.gyro_random_walk) +
          "       # [ rad / s^2 / sqrt(Hz) ] ( gyro bias diffusion )\n";
  text += "accelerometer_noise_density: " + internal::YamlDouble(imu.noise.accel_noise_density) +
          "  # [ m / s^2 / sqrt(Hz) ]   ( accel \"white noise\" )\n";
  text += "accelerometer_random_walk: " + internal::YamlDouble(imu.noise.accel_random_walk) +
          "    # [ m / s^3 / sqrt(Hz) ].  ( accel bias diffusion )\n";
  return core::WriteFileAtomically(path, text);
}

core::Expected<std::string> ResolveMav0Folder(const std::string& root) {
  std::error_code ec;
  if (fs::is_directory(root + "/mav0", ec)) return root + "/mav0";
  if (fs::is_directory(root + "/cam0", ec) || fs::is_directory(root + "/imu0", ec)) return root;
  if (!fs::is_directory(root, ec)) return core::NotFound(root + ": no such folder");
  return core::NotFound(root +
                        ": not an ASL dataset (no mav0/ folder, and no cam0/ or imu0/ in it)");
}

core::Expected<sensors::Rig> ReadEurocRig(const std::string& mav0_dir) {
  const std::string imu_path = mav0_dir + "/imu0/sensor.yaml";
  LONGMAP_ASSIGN_OR_RETURN(EurocImuYaml imu, ReadEurocImuYaml(imu_path));
  sensors::Rig rig;
  rig.imu = imu.imu;
  rig.imu.label = "imu0";
  const core::SE3 T_I_B = imu.T_B_S.Inverse();
  for (int i = 0;; ++i) {
    const std::string label = "cam" + std::to_string(i);
    const std::string dir = mav0_dir + "/" + label;
    std::error_code ec;
    if (i > 0 && !fs::is_directory(dir, ec)) break;
    const std::string path = dir + "/sensor.yaml";
    LONGMAP_ASSIGN_OR_RETURN(EurocCameraYaml camera, ReadEurocCameraYaml(path));
    if (i == 0) {
      rig.time_offset_ns = camera.time_offset_ns;
    } else if (camera.time_offset_ns != rig.time_offset_ns) {
      return core::InvalidArgument(path + ": key 'timeshift_cam_imu' is " +
                                   std::to_string(camera.time_offset_ns) + " ns but cam0 has " +
                                   std::to_string(rig.time_offset_ns) +
                                   " ns; a rig has one camera-IMU time offset");
    }
    rig.cameras.push_back(
        sensors::RigCamera{label, std::move(camera.camera), T_I_B * camera.T_B_S, camera.rate_hz});
  }
  const core::Status valid = rig.Validate();
  if (!valid.ok()) return valid.WithContext(mav0_dir);
  return rig;
}

core::Status WriteEurocRig(const std::string& mav0_dir, const sensors::Rig& rig) {
  LONGMAP_RETURN_IF_ERROR(rig.Validate().WithContext("writing the rig to " + mav0_dir));
  std::error_code ec;
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const std::string dir = mav0_dir + "/cam" + std::to_string(i);
    fs::create_directories(dir, ec);
    if (ec) return core::IoError(dir + ": cannot create folder: " + ec.message());
    LONGMAP_RETURN_IF_ERROR(
        WriteEurocCameraYaml(dir + "/sensor.yaml", rig.cameras[i], rig.time_offset_ns));
  }
  const std::string imu_dir = mav0_dir + "/imu0";
  fs::create_directories(imu_dir, ec);
  if (ec) return core::IoError(imu_dir + ": cannot create folder: " + ec.message());
  return WriteEurocImuYaml(imu_dir + "/sensor.yaml", rig.imu);
}

}  // namespace longmap::io
