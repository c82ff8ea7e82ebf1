#include "shared/io/kalibr_calibration.h"

#include <cmath>
#include <optional>
#include <vector>

#include "shared/core/atomic_file.h"
#include "shared/core/yaml_options.h"
#include "shared/io/calibration_yaml.h"

namespace longmap::io {
namespace {

using Rows = std::vector<std::vector<double>>;

// T_cn_cnm1 is redundant with the T_cam_imu pair; a disagreement means a hand-edited file.
constexpr double kMaxChainTranslationErrorM = 1e-3;
constexpr double kMaxChainRotationErrorRad = 1e-3;

// Flattens a 4x4 list of rows, recording a shape error against `key`.
std::vector<double> FlattenRows(core::YamlOptionsReader& reader, const std::string& key,
                                const Rows& rows) {
  bool ok = rows.size() == 4;
  for (const auto& row : rows) ok = ok && row.size() == 4;
  if (!ok) {
    reader.Fail(key, "must be a 4x4 matrix given as 4 rows of 4 numbers");
    return {};
  }
  std::vector<double> flat;
  for (const auto& row : rows) flat.insert(flat.end(), row.begin(), row.end());
  return flat;
}

struct KalibrCameraFields {
  std::string label;
  std::string camera_model;
  std::string distortion_model;
  std::vector<double> intrinsics;
  std::vector<double> coefficients;
  std::vector<int> resolution;
  std::vector<double> T_cam_imu;
  std::optional<std::vector<double>> T_cn_cnm1;
  double timeshift_s = 0.0;
  sensors::CameraModelType type = sensors::CameraModelType::kPinholeRadtan;
};

KalibrCameraFields ReadCameraFields(core::YamlOptionsReader& cam, const std::string& label) {
  KalibrCameraFields f;
  f.label = label;
  Rows T_cam_imu;
  cam.ReadRequired("camera_model", &f.camera_model);
  cam.ReadRequired("intrinsics", &f.intrinsics);
  cam.ReadRequired("distortion_model", &f.distortion_model);
  cam.ReadRequired("distortion_coeffs", &f.coefficients);
  cam.ReadRequired("resolution", &f.resolution);
  cam.ReadRequired("T_cam_imu", &T_cam_imu);
  cam.Read("timeshift_cam_imu", &f.timeshift_s);
  internal::TolerateKeys(cam, {"rostopic", "cam_overlaps"});
  if (cam.Has("T_cam_imu")) f.T_cam_imu = FlattenRows(cam, "T_cam_imu", T_cam_imu);
  if (cam.Has("T_cn_cnm1")) {
    Rows T_cn_cnm1;
    cam.Read("T_cn_cnm1", &T_cn_cnm1);
    f.T_cn_cnm1 = FlattenRows(cam, "T_cn_cnm1", T_cn_cnm1);
  }

  if (cam.Has("camera_model") && f.camera_model != "pinhole") {
    cam.Fail("camera_model", "must be 'pinhole' (omni, eucm and ds are not supported), got '" +
                                 f.camera_model + "'");
  }
  if (cam.Has("intrinsics") && f.intrinsics.size() != 4) {
    cam.Fail("intrinsics",
             "must be [fu, fv, cu, cv], got " + std::to_string(f.intrinsics.size()) + " numbers");
  }
  if (cam.Has("resolution") && f.resolution.size() != 2) {
    cam.Fail("resolution",
             "must be [width, height], got " + std::to_string(f.resolution.size()) + " numbers");
  }
  size_t num_coefficients = 4;
  if (f.distortion_model == "radtan") {
    f.type = sensors::CameraModelType::kPinholeRadtan;
  } else if (f.distortion_model == "equidistant") {
    f.type = sensors::CameraModelType::kPinholeEquidistant;
  } else if (f.distortion_model == "fov") {
    f.type = sensors::CameraModelType::kFov;
    num_coefficients = 1;
  } else if (f.distortion_model == "none") {
    f.type = sensors::CameraModelType::kPinholeRadtan;  // radtan with zero coefficients
    num_coefficients = 0;
  } else if (cam.Has("distortion_model")) {
    cam.Fail("distortion_model",
             "must be radtan, equidistant, fov or none, got '" + f.distortion_model + "'");
  }
  if (cam.Has("distortion_coeffs") && f.coefficients.size() != num_coefficients) {
    cam.Fail("distortion_coeffs", "must have " + std::to_string(num_coefficients) +
                                      " numbers for " + f.distortion_model + ", got " +
                                      std::to_string(f.coefficients.size()));
  }
  if (f.distortion_model == "none") f.coefficients = {0.0, 0.0, 0.0, 0.0};
  return f;
}

std::string RowsText(const Eigen::Matrix4d& T) {
  std::string out;
  for (int r = 0; r < 4; ++r) {
    out += "  - " + internal::YamlDoubleList({T(r, 0), T(r, 1), T(r, 2), T(r, 3)}) + "\n";
  }
  return out;
}

const char* KalibrDistortionName(sensors::CameraModelType type) {
  switch (type) {
    case sensors::CameraModelType::kPinholeRadtan:
      return "radtan";
    case sensors::CameraModelType::kPinholeEquidistant:
      return "equidistant";
    case sensors::CameraModelType::kFov:
      return "fov";
  }
  return "radtan";
}

}  // namespace

core::Expected<sensors::Rig> ReadKalibrCamchain(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const YAML::Node root, core::LoadYamlFile(path));
  core::YamlOptionsReader reader(root, path);
  std::vector<KalibrCameraFields> fields;
  for (int i = 0; reader.Has("cam" + std::to_string(i)); ++i) {
    const std::string label = "cam" + std::to_string(i);
    fields.push_back(ReadCameraFields(reader.Child(label), label));
  }
  if (fields.empty()) reader.Fail("cam0", "is required but missing");
  LONGMAP_RETURN_IF_ERROR(reader.Finish());

  sensors::Rig rig;
  std::vector<core::SE3> T_C_I;
  for (size_t i = 0; i < fields.size(); ++i) {
    KalibrCameraFields& f = fields[i];
    const YAML::Node cam_node = root[f.label];
    const std::string key_prefix = f.label + ".";
    LONGMAP_ASSIGN_OR_RETURN(
        const core::SE3 T_cam_imu,
        internal::PoseFromRowMajor(f.T_cam_imu, internal::Where(path, cam_node["T_cam_imu"]),
                                   key_prefix + "T_cam_imu"));
    T_C_I.push_back(T_cam_imu);
    if (f.T_cn_cnm1.has_value() && i > 0) {
      const std::string where = internal::Where(path, cam_node["T_cn_cnm1"]);
      LONGMAP_ASSIGN_OR_RETURN(
          const core::SE3 T_cn_cnm1,
          internal::PoseFromRowMajor(*f.T_cn_cnm1, where, key_prefix + "T_cn_cnm1"));
      const core::SE3 expected = T_C_I[i] * T_C_I[i - 1].Inverse();
      const double dt_m = core::TranslationDistance(T_cn_cnm1, expected);
      const double dr_rad = core::RotationDistance(T_cn_cnm1, expected);
      if (dt_m > kMaxChainTranslationErrorM || dr_rad > kMaxChainRotationErrorRad) {
        return core::InvalidArgument(
            where + ": key '" + key_prefix + "T_cn_cnm1' disagrees with T_cam_imu of " +
            fields[i - 1].label + " and " + f.label + " by " + internal::ShortDouble(dt_m) +
            " m and " + internal::ShortDouble(dr_rad) + " rad");
      }
    }
    const core::TimeNs offset_ns = core::SecondsToNs(f.timeshift_s);
    if (i == 0) {
      rig.time_offset_ns = offset_ns;
    } else if (offset_ns != rig.time_offset_ns) {
      return core::InvalidArgument(
          internal::Where(path, cam_node["timeshift_cam_imu"]) + ": key '" + key_prefix +
          "timeshift_cam_imu' is " + core::FormatDouble(f.timeshift_s) + " s but cam0 has " +
          core::FormatDouble(fields[0].timeshift_s) + " s; a rig has one camera-IMU time offset");
    }
    std::vector<double> params = f.intrinsics;
    params.insert(params.end(), f.coefficients.begin(), f.coefficients.end());
    LONGMAP_ASSIGN_OR_RETURN(
        sensors::Camera camera,
        internal::CreateCamera(f.type, f.resolution[0], f.resolution[1], std::move(params),
                               internal::Where(path, cam_node["intrinsics"]) + ": key '" +
                                   key_prefix + "intrinsics'"));
    sensors::RigCamera rig_camera{f.label, std::move(camera), T_cam_imu.Inverse()};
    rig.cameras.push_back(std::move(rig_camera));
  }
  return rig;
}

core::Expected<sensors::ImuCalibration> ReadKalibrImu(const std::string& path) {
  LONGMAP_ASSIGN_OR_RETURN(const YAML::Node root, core::LoadYamlFile(path));
  core::YamlOptionsReader reader(root, path);
  const bool nested = reader.Has("imu0");
  core::YamlOptionsReader& imu_reader = nested ? reader.Child("imu0") : reader;
  if (nested && root.IsMap()) {
    // Kalibr's multi-IMU results list imu1, imu2, ...; we calibrate against imu0 only.
    for (const auto& entry : root) {
      const std::string key = entry.first.as<std::string>();
      if (key.size() > 3 && key.rfind("imu", 0) == 0 &&
          key.find_first_not_of("0123456789", 3) == std::string::npos) {
        reader.Raw(key);
      }
    }
  }
  sensors::ImuCalibration imu;
  imu_reader.ReadRequired("accelerometer_noise_density", &imu.noise.accel_noise_density);
  imu_reader.ReadRequired("accelerometer_random_walk", &imu.noise.accel_random_walk);
  imu_reader.ReadRequired("gyroscope_noise_density", &imu.noise.gyro_noise_density);
  imu_reader.ReadRequired("gyroscope_random_walk", &imu.noise.gyro_random_walk);
  imu_reader.ReadRequired("update_rate", &imu.rate_hz);
  internal::TolerateKeys(imu_reader, {"rostopic", "T_i_b", "model", "time_offset"});
  LONGMAP_RETURN_IF_ERROR(reader.Finish());
  const core::Status valid = imu.Validate();
  if (!valid.ok()) return valid.WithContext(path);
  return imu;
}

core::Expected<sensors::Rig> ReadKalibrRig(const std::string& camchain_path,
                                           const std::string& imu_path) {
  LONGMAP_ASSIGN_OR_RETURN(sensors::Rig rig, ReadKalibrCamchain(camchain_path));
  LONGMAP_ASSIGN_OR_RETURN(rig.imu, ReadKalibrImu(imu_path));
  const core::Status valid = rig.Validate();
  if (!valid.ok()) return valid.WithContext(camchain_path);
  return rig;
}

core::Status WriteKalibrCamchain(const std::string& path, const sensors::Rig& rig) {
  LONGMAP_RETURN_IF_ERROR(rig.Validate().WithContext("writing the rig to " + path));
  std::string text;
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const sensors::RigCamera& camera = rig.cameras[i];
    const std::vector<double>& params = camera.camera.params();
    const core::SE3 T_cam_imu = camera.T_I_C.Inverse();
    // Keys in Kalibr's (alphabetical) order.
    text += "cam" + std::to_string(i) + ":\n";
    text += "  T_cam_imu:\n" + RowsText(T_cam_imu.Matrix());
    if (i > 0) {
      const core::SE3 T_cn_cnm1 = T_cam_imu * rig.cameras[i - 1].T_I_C;
      text += "  T_cn_cnm1:\n" + RowsText(T_cn_cnm1.Matrix());
    }
    text += "  camera_model: pinhole\n";
    text += "  distortion_coeffs: " + internal::YamlDoubleList({params.begin() + 4, params.end()}) +
            "\n";
    text += std::string("  distortion_model: ") + KalibrDistortionName(camera.camera.type()) + "\n";
    text +=
        "  intrinsics: " + internal::YamlDoubleList({params.begin(), params.begin() + 4}) + "\n";
    text += "  resolution: [" + std::to_string(camera.camera.width()) + ", " +
            std::to_string(camera.camera.height()) + "]\n";
    text += "  rostopic: " + internal::YamlString("/" + camera.label + "/image_raw") + "\n";
    text += "  timeshift_cam_imu: " + internal::YamlDouble(core::NsToSeconds(rig.time_offset_ns)) +
            "\n";
  }
  return core::WriteFileAtomically(path, text);
}

core::Status WriteKalibrImu(const std::string& path, const sensors::ImuCalibration& imu) {
  LONGMAP_RETURN_IF_ERROR(imu.Validate().WithContext("writing the IMU to " + path));
  std::string text;
  text += "#Accelerometers\n";
  text += "accelerometer_noise_density: " + internal::YamlDouble(imu.noise.accel_noise_density) +
          "   #Noise density (continuous-time)\n";
  text += "accelerometer_random_walk: " + internal::YamlDouble(imu.noise.accel_random_walk) +
          "   #Bias random walk\n";
  text += "\n#Gyroscopes\n";
  text += "gyroscope_noise_density: " + internal::YamlDouble(imu.noise.gyro_noise_density) +
          "   #Noise density (continuous-time)\n";
  text += "gyroscope_random_walk: " + internal::YamlDouble(imu.noise.gyro_random_walk) +
          "   #Bias random walk\n";
  text += "\n";
  text += "rostopic: " + internal::YamlString("/" + imu.label) + "   #the IMU ROS topic\n";
  text += "update_rate: " + internal::YamlDouble(imu.rate_hz) +
          "   #Hz (for discretization of the values above)\n";
  return core::WriteFileAtomically(path, text);
}

}  // namespace longmap::io
