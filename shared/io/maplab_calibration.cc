#include "shared/io/maplab_calibration.h"

#include <cstdint>
#include <cstdio>
#include <vector>

#include "shared/core/atomic_file.h"
#include "shared/core/log.h"
#include "shared/core/yaml_options.h"
#include "shared/io/calibration_yaml.h"

namespace longmap::io {
namespace {

// maplab's defaults for the IMU keys we do not model (imu-adis16488.yaml).
constexpr double kDefaultSaturationAccelMps2 = 150.0;
constexpr double kDefaultSaturationGyroRadps = 7.5;

uint64_t Fnv1a64(const std::string& text, uint64_t seed) {
  uint64_t hash = seed;
  for (const char ch : text) {
    hash ^= static_cast<unsigned char>(ch);
    hash *= 1099511628211ull;
  }
  return hash;
}

// A 128-bit maplab id (32 hex digits) that depends only on `name`: same rig, same file.
std::string IdFromName(const std::string& name) {
  char buffer[33];
  std::snprintf(buffer, sizeof(buffer), "%016llx%016llx",
                static_cast<unsigned long long>(Fnv1a64(name, 14695981039346656037ull)),
                static_cast<unsigned long long>(Fnv1a64(name, 0x9e3779b97f4a7c15ull)));
  return buffer;
}

const char* MaplabDistortionName(sensors::CameraModelType type) {
  switch (type) {
    case sensors::CameraModelType::kPinholeRadtan: return "radial-tangential";
    case sensors::CameraModelType::kPinholeEquidistant: return "equidistant";
    case sensors::CameraModelType::kFov: return "fisheye";
  }
  return "radial-tangential";
}

// One entry of `cameras:`; its reader is separate from the file's, so it is finished here.
core::Expected<sensors::RigCamera> ReadCameraEntry(const YAML::Node& entry,
                                                   const std::string& path) {
  core::YamlOptionsReader reader(entry, path);
  core::YamlOptionsReader& cam = reader.Child("camera");
  if (!reader.Has("camera")) reader.Fail("camera", "is required but missing");
  std::string label;
  std::string id;
  std::string type;
  std::string distortion_type;
  int64_t line_delay_ns = 0;
  int width = 0;
  int height = 0;
  cam.ReadRequired("label", &label);
  cam.Read("id", &id);
  internal::TolerateKeys(cam, {"description", "topic"});
  cam.Read("line-delay-nanoseconds", &line_delay_ns);
  cam.ReadRequired("image_height", &height);
  cam.ReadRequired("image_width", &width);
  cam.ReadRequired("type", &type);
  const std::vector<double> intrinsics = internal::ReadRowsColsData(cam, "intrinsics", 4, 1);
  core::YamlOptionsReader& distortion = cam.Child("distortion");
  if (!cam.Has("distortion")) cam.Fail("distortion", "is required but missing");
  distortion.ReadRequired("type", &distortion_type);
  const std::vector<double> coefficients =
      distortion.Has("parameters") || distortion_type != "none"
          ? internal::ReadColumnVector(distortion, "parameters")
          : std::vector<double>();
  const std::vector<double> T_B_C = internal::ReadRowsColsData(reader, "T_B_C", 4, 4);

  if (cam.Has("type") && type != "pinhole") {
    cam.Fail("type", "must be 'pinhole' (unified-projection is not supported), got '" + type +
                         "'");
  }
  sensors::CameraModelType model = sensors::CameraModelType::kPinholeRadtan;
  size_t num_coefficients = 4;
  if (distortion_type == "radial-tangential") {
    model = sensors::CameraModelType::kPinholeRadtan;
  } else if (distortion_type == "equidistant") {
    model = sensors::CameraModelType::kPinholeEquidistant;
  } else if (distortion_type == "fisheye") {
    model = sensors::CameraModelType::kFov;
    num_coefficients = 1;
  } else if (distortion_type == "none") {
    num_coefficients = 0;
  } else if (distortion.Has("type")) {
    distortion.Fail("type", "must be radial-tangential, equidistant, fisheye or none, got '" +
                                distortion_type + "'");
  }
  if (distortion.Has("parameters") && coefficients.size() != num_coefficients) {
    distortion.Child("parameters")
        .Fail("data", "must have " + std::to_string(num_coefficients) + " numbers for " +
                          distortion_type + ", got " + std::to_string(coefficients.size()));
  }
  LONGMAP_RETURN_IF_ERROR(reader.Finish());
  if (line_delay_ns != 0) {
    LONGMAP_LOG_WARN("{}: camera '{}' has line-delay-nanoseconds {}; rolling shutter is not "
                     "modelled, the camera is treated as global shutter",
                     internal::Where(path, entry["camera"]), label, line_delay_ns);
  }

  LONGMAP_ASSIGN_OR_RETURN(
      const core::SE3 T_I_C,
      internal::PoseFromRowMajor(T_B_C, internal::Where(path, entry["T_B_C"]), "T_B_C"));
  std::vector<double> params = intrinsics;
  if (distortion_type == "none") {
    params.insert(params.end(), {0.0, 0.0, 0.0, 0.0});
  } else {
    params.insert(params.end(), coefficients.begin(), coefficients.end());
  }
  LONGMAP_ASSIGN_OR_RETURN(
      sensors::Camera camera,
      internal::CreateCamera(model, width, height, std::move(params),
                             internal::Where(path, entry["camera"]["intrinsics"]) +
                                 ": key 'camera.intrinsics'"));
  return sensors::RigCamera{label, std::move(camera), T_I_C};
}

}  // namespace

core::Expected<sensors::Rig> ReadMaplabNCamera(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const YAML::Node root, core::LoadYamlFile(path));
  core::YamlOptionsReader reader(root, path);
  sensors::Rig rig;
  std::string id;
  reader.ReadRequired("label", &rig.label);
  reader.Read("id", &id);
  internal::TolerateKeys(reader, {"description"});
  const YAML::Node cameras = reader.Raw("cameras");
  if (!reader.Has("cameras")) {
    reader.Fail("cameras", "is required but missing");
  } else if (!cameras.IsSequence() || cameras.size() == 0) {
    reader.Fail("cameras", "must be a non-empty list of '- camera: {...}  T_B_C: {...}'");
  }
  LONGMAP_RETURN_IF_ERROR(reader.Finish());
  for (size_t i = 0; i < cameras.size(); ++i) {
    LONGMAP_ASSIGN_OR_RETURN(sensors::RigCamera camera, ReadCameraEntry(cameras[i], path));
    rig.cameras.push_back(std::move(camera));
  }
  return rig;
}

core::Expected<sensors::ImuCalibration> ReadMaplabImu(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const YAML::Node root, core::LoadYamlFile(path));
  core::YamlOptionsReader reader(root, path);
  sensors::ImuCalibration imu;
  std::string id;
  std::string sensor_type;
  double saturation_accel_mps2 = 0.0;
  double saturation_gyro_radps = 0.0;
  reader.Read("id", &id);
  reader.Read("hardware_id", &imu.label);
  reader.Read("sensor_type", &sensor_type);
  internal::TolerateKeys(reader, {"description", "topic"});
  reader.Read("saturation_accel_max_mps2", &saturation_accel_mps2);
  reader.Read("saturation_gyro_max_radps", &saturation_gyro_radps);
  reader.Read("gravity_magnitude_mps2", &imu.gravity_mps2);
  if (!reader.Has("sigmas")) reader.Fail("sigmas", "is required but missing");
  core::YamlOptionsReader& sigmas = reader.Child("sigmas");
  sigmas.ReadRequired("acc_noise_density", &imu.noise.accel_noise_density);
  sigmas.ReadRequired("acc_bias_random_walk_noise_density", &imu.noise.accel_random_walk);
  sigmas.ReadRequired("gyro_noise_density", &imu.noise.gyro_noise_density);
  sigmas.ReadRequired("gyro_bias_random_walk_noise_density", &imu.noise.gyro_random_walk);
  if (reader.Has("sensor_type") && sensor_type != "IMU") {
    reader.Fail("sensor_type", "must be 'IMU', got '" + sensor_type + "'");
  }
  LONGMAP_RETURN_IF_ERROR(reader.Finish());
  const core::Status valid = imu.Validate();
  if (!valid.ok()) return valid.WithContext(path);
  return imu;
}

core::Expected<sensors::Rig> ReadMaplabRig(const std::string& ncamera_path,
                                           const std::string& imu_path) {
  LONGMAP_ASSIGN_OR_RETURN(sensors::Rig rig, ReadMaplabNCamera(ncamera_path));
  LONGMAP_ASSIGN_OR_RETURN(rig.imu, ReadMaplabImu(imu_path));
  const core::Status valid = rig.Validate();
  if (!valid.ok()) return valid.WithContext(ncamera_path);
  return rig;
}

core::Status WriteMaplabNCamera(const std::string& path, const sensors::Rig& rig) {
  LONGMAP_RETURN_IF_ERROR(rig.Validate().WithContext("writing the rig to " + path));
  std::string text;
  text += "label: " + internal::YamlString(rig.label) + "\n";
  text += "id: " + IdFromName("ncamera/" + rig.label) + "\n";
  text += "cameras:\n";
  for (const sensors::RigCamera& camera : rig.cameras) {
    const std::vector<double>& params = camera.camera.params();
    const std::vector<double> coefficients(params.begin() + 4, params.end());
    text += "- camera:\n";
    text += "    label: " + internal::YamlString(camera.label) + "\n";
    text += "    id: " + IdFromName("camera/" + rig.label + "/" + camera.label) + "\n";
    text += "    line-delay-nanoseconds: 0\n";
    text += "    image_height: " + std::to_string(camera.camera.height()) + "\n";
    text += "    image_width: " + std::to_string(camera.camera.width()) + "\n";
    text += "    type: pinhole\n";
    text += "    intrinsics:\n      cols: 1\n      rows: 4\n";
    text += "      data: " + internal::YamlDoubleList({params.begin(), params.begin() + 4}) + "\n";
    text += "    distortion:\n";
    text += std::string("      type: ") + MaplabDistortionName(camera.camera.type()) + "\n";
    text += "      parameters:\n        cols: 1\n";
    text += "        rows: " + std::to_string(coefficients.size()) + "\n";
    text += "        data: " + internal::YamlDoubleList(coefficients) + "\n";
    text += "  T_B_C:\n    cols: 4\n    rows: 4\n";
    text += "    data: " + internal::YamlMatrix4Data(camera.T_I_C.Matrix(), 11) + "\n";
  }
  return core::WriteFileAtomically(path, text);
}

core::Status WriteMaplabImu(const std::string& path, const sensors::ImuCalibration& imu) {
  LONGMAP_RETURN_IF_ERROR(imu.Validate().WithContext("writing the IMU to " + path));
  std::string text;
  text += "id: " + IdFromName("imu/" + imu.label) + "\n";
  text += "hardware_id: " + internal::YamlString(imu.label) + "\n";
  text += "sensor_type: IMU\n";
  text += "sigmas:\n";
  text += "  acc_noise_density: " + internal::YamlDouble(imu.noise.accel_noise_density) + "\n";
  text += "  acc_bias_random_walk_noise_density: " +
          internal::YamlDouble(imu.noise.accel_random_walk) + "\n";
  text += "  gyro_noise_density: " + internal::YamlDouble(imu.noise.gyro_noise_density) + "\n";
  text += "  gyro_bias_random_walk_noise_density: " +
          internal::YamlDouble(imu.noise.gyro_random_walk) + "\n";
  text += "saturation_accel_max_mps2: " + internal::YamlDouble(kDefaultSaturationAccelMps2) + "\n";
  text += "saturation_gyro_max_radps: " + internal::YamlDouble(kDefaultSaturationGyroRadps) + "\n";
  text += "gravity_magnitude_mps2: " + internal::YamlDouble(imu.gravity_mps2) + "\n";
  return core::WriteFileAtomically(path, text);
}

}  // namespace longmap::io
