#include "shared/io/euroc_rig_file.h"

#include <filesystem>
#include <vector>

#include "shared/core/yaml_options.h"
#include "shared/io/calibration_yaml.h"

namespace longmap::io {
namespace {

struct CameraSection {
  std::string label, type, comment, model, distortion_model;
  double rate_hz = 20.0;
  std::vector<int> resolution;
  std::vector<double> intrinsics, distortion, T_BS;
};

core::Status Bad(const std::string& path, const std::string& key, const std::string& what) {
  return core::InvalidArgument(path + ": key '" + key + "' " + what);
}

core::Expected<sensors::CameraModelType> ModelType(const std::string& path,
                                                   const CameraSection& c) {
  if (c.model != "pinhole") {
    return Bad(path, c.label + ".camera_model", "must be 'pinhole', got '" + c.model + "'");
  }
  if (c.distortion_model == "radial-tangential") return sensors::CameraModelType::kPinholeRadtan;
  if (c.distortion_model == "equidistant") return sensors::CameraModelType::kPinholeEquidistant;
  if (c.distortion_model == "fov") return sensors::CameraModelType::kFov;
  return Bad(path, c.label + ".distortion_model",
             "must be radial-tangential, equidistant or fov, got '" + c.distortion_model + "'");
}

}  // namespace

core::Expected<sensors::Rig> ReadEurocRigFile(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(YAML::Node root, core::LoadYamlFile(path));
  core::YamlOptionsReader reader(root, path);
  std::vector<CameraSection> sections;
  for (const std::string label : {"cam0", "cam1", "cam2", "cam3"}) {
    if (!reader.Has(label)) continue;
    core::YamlOptionsReader& s = reader.Child(label);
    CameraSection c;
    c.label = label;
    s.ReadRequired("sensor_type", &c.type);
    s.Read("comment", &c.comment);
    c.T_BS = internal::ReadRowsColsData(s, "T_BS", 4, 4);
    s.ReadRequired("rate_hz", &c.rate_hz);
    s.ReadRequired("resolution", &c.resolution);
    s.ReadRequired("camera_model", &c.model);
    s.ReadRequired("intrinsics", &c.intrinsics);
    s.ReadRequired("distortion_model", &c.distortion_model);
    s.ReadRequired("distortion_coefficients", &c.distortion);
    sections.push_back(std::move(c));
  }
  sensors::Rig rig;
  rig.label = std::filesystem::path(path).stem().string();
  core::YamlOptionsReader& imu = reader.Child("imu0");
  std::string imu_type, imu_comment;
  imu.ReadRequired("sensor_type", &imu_type);
  imu.Read("comment", &imu_comment);
  const std::vector<double> imu_T_BS = internal::ReadRowsColsData(imu, "T_BS", 4, 4);
  imu.ReadRequired("rate_hz", &rig.imu.rate_hz);
  imu.ReadRequired("gyroscope_noise_density", &rig.imu.noise.gyro_noise_density);
  imu.ReadRequired("gyroscope_random_walk", &rig.imu.noise.gyro_random_walk);
  imu.ReadRequired("accelerometer_noise_density", &rig.imu.noise.accel_noise_density);
  imu.ReadRequired("accelerometer_random_walk", &rig.imu.noise.accel_random_walk);
  LONGMAP_RETURN_IF_ERROR(reader.Finish());

  if (imu_type != "imu")
    return Bad(path, "imu0.sensor_type", "must be 'imu', got '" + imu_type + "'");
  LONGMAP_ASSIGN_OR_RETURN(const core::SE3 T_B_I,
                           internal::PoseFromRowMajor(imu_T_BS, path, "imu0.T_BS"));
  if (T_B_I.t().norm() > 1e-9 ||
      core::AngularDistance(T_B_I.q(), Eigen::Quaterniond::Identity()) > 1e-9) {
    return Bad(path, "imu0.T_BS", "must be the identity (the body frame is the IMU)");
  }
  for (const CameraSection& c : sections) {
    if (c.type != "camera") {
      return Bad(path, c.label + ".sensor_type", "must be 'camera', got '" + c.type + "'");
    }
    if (c.resolution.size() != 2)
      return Bad(path, c.label + ".resolution", "must be [width, height]");
    if (c.intrinsics.size() != 4) {
      return Bad(path, c.label + ".intrinsics", "must be [fu, fv, cu, cv]");
    }
    LONGMAP_ASSIGN_OR_RETURN(const sensors::CameraModelType type, ModelType(path, c));
    LONGMAP_ASSIGN_OR_RETURN(const core::SE3 T_I_C,
                             internal::PoseFromRowMajor(c.T_BS, path, c.label + ".T_BS"));
    std::vector<double> params = c.intrinsics;
    params.insert(params.end(), c.distortion.begin(), c.distortion.end());
    auto camera = sensors::Camera::Create(type, c.resolution[0], c.resolution[1], params);
    if (!camera.ok()) return camera.status().WithContext(path + ": " + c.label);
    rig.cameras.push_back(sensors::RigCamera{c.label, *camera, T_I_C, c.rate_hz});
  }
  if (rig.cameras.empty()) return core::InvalidArgument(path + ": no camera section (cam0)");
  LONGMAP_RETURN_IF_ERROR(rig.Validate().WithContext(path));
  return rig;
}

}  // namespace longmap::io
