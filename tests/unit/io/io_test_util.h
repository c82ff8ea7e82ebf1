#pragma once

// Helpers of the io tests: a temporary folder that cleans up after itself, file writing, edited
// fixtures and the malformed-file check of the calibration readers, a calibrated test rig and rig
// comparison.

#include <stdlib.h>  // mkdtemp

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "shared/core/atomic_file.h"
#include "shared/core/se3.h"
#include "shared/sensors/rig.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::io::testing {

class TempFolder {
 public:
  TempFolder() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "longmap_io_test_XXXXXX").string();
    LONGMAP_CHECK(::mkdtemp(pattern.data()) != nullptr, "mkdtemp failed");
    path_ = pattern;
  }
  ~TempFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;

  const std::string& path() const { return path_; }
  std::string Join(const std::string& relative) const { return path_ + "/" + relative; }

 private:
  std::string path_;
};

// Writes `text` to `path`, creating the parent folders.
inline void WriteText(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  LONGMAP_CHECK(out.good(), "cannot write " + path);
}

inline std::string ReadText(const std::string& path) {
  core::Expected<std::string> text = core::ReadFileToString(path);
  LONGMAP_CHECK(text.ok(), text.status().ToString());
  return *text;
}

// Every regular file under `root`, by path relative to it, with its bytes.
inline std::map<std::string, std::string> ReadTree(const std::string& root) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (entry.is_regular_file()) {
      files[std::filesystem::relative(entry.path(), root).string()] = ReadText(entry.path());
    }
  }
  return files;
}

// `text` with the first occurrence of `from` replaced by `to`; `from` must occur (a fixture edit
// that silently matches nothing would test the unedited file).
inline std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t pos = text.find(from);
  LONGMAP_CHECK(pos != std::string::npos, "fixture does not contain " + from);
  return text.replace(pos, from.size(), to);
}

// A malformed calibration file and the exact message its reader must fail with.
struct MalformedCase {
  const char* name;
  std::string text;
  std::string message;  // after "<path>:"
};

// The gtest name of a parameterized MalformedCase (INSTANTIATE_TEST_SUITE_P's last argument).
inline std::string MalformedCaseName(const ::testing::TestParamInfo<MalformedCase>& info) {
  return info.param.name;
}

// Writes the case's text to `file_name` in a fresh folder, reads it with `read` (path ->
// Expected<T>) and expects the failure "<path>:<message>".
template <typename ReadFunction>
void ExpectMalformedRejected(const std::string& file_name, const MalformedCase& c,
                             const ReadFunction& read) {
  TempFolder dir;
  const std::string path = dir.Join(file_name);
  WriteText(path, c.text);
  const auto result = read(path);
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().message(), path + ":" + c.message);
}

inline sensors::Camera MakeCamera(sensors::CameraModelType type, int width, int height,
                                  std::vector<double> params) {
  core::Expected<sensors::Camera> camera = sensors::Camera::Create(type, width, height, params);
  LONGMAP_CHECK(camera.ok(), camera.status().ToString());
  return *camera;
}

// A rig with values that do not survive a sloppy writer: non-round numbers, a rotated camera, a
// non-zero time offset and the three camera models.
inline sensors::Rig MakeTestRig(int num_cameras = 3) {
  sensors::Rig rig;
  rig.label = "test rig";
  rig.time_offset_ns = -1234567;
  rig.imu.rate_hz = 200.0;
  rig.imu.noise.accel_noise_density = 2.0000e-3;
  rig.imu.noise.accel_random_walk = 3.0000e-3;
  rig.imu.noise.gyro_noise_density = 1.6968e-04;
  rig.imu.noise.gyro_random_walk = 1.9393e-05;
  const std::vector<sensors::Camera> cameras = {
      MakeCamera(sensors::CameraModelType::kPinholeRadtan, 64, 48,
                 {45.8654, 45.7296, 31.7215, 24.8375, -0.28340811, 0.07395907, 0.00019359,
                  1.76187114e-05}),
      MakeCamera(sensors::CameraModelType::kPinholeEquidistant, 64, 48,
                 {38.1, 38.3, 32.2, 23.9, 0.01, -0.002, 0.0003, -4e-05}),
      MakeCamera(sensors::CameraModelType::kFov, 64, 48, {30.25, 30.5, 31.1, 24.2, 0.921})};
  for (int i = 0; i < num_cameras; ++i) {
    core::Vector6d xi;
    xi << 0.011 * (i + 1), -0.064676986768 + 0.1 * i, 0.00981073058949, 1.57 + 0.01 * i, 0.02,
        -0.03 * i;
    rig.cameras.push_back(sensors::RigCamera{"cam" + std::to_string(i),
                                             cameras[static_cast<size_t>(i)], core::SE3::Exp(xi),
                                             20.0});
  }
  return rig;
}

inline void ExpectCamerasEqual(const sensors::Camera& a, const sensors::Camera& b) {
  EXPECT_EQ(a.type(), b.type());
  EXPECT_EQ(a.width(), b.width());
  EXPECT_EQ(a.height(), b.height());
  EXPECT_EQ(a.params(), b.params());  // shortest round-trip text: bit-exact
}

// What every format stores: camera models and extrinsics; the rest is compared by the caller.
inline void ExpectCamerasAndExtrinsicsEqual(const sensors::Rig& a, const sensors::Rig& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (size_t i = 0; i < a.cameras.size(); ++i) {
    SCOPED_TRACE("camera " + std::to_string(i));
    EXPECT_EQ(a.cameras[i].label, b.cameras[i].label);
    ExpectCamerasEqual(a.cameras[i].camera, b.cameras[i].camera);
    EXPECT_TRUE(longmap::testing::PosesNear(a.cameras[i].T_I_C, b.cameras[i].T_I_C,
                                            /*max_translation_m=*/1e-14,
                                            /*max_rotation_rad=*/1e-14));
  }
}

inline void ExpectImuNoiseEqual(const sensors::ImuCalibration& a,
                                const sensors::ImuCalibration& b) {
  EXPECT_EQ(a.noise.accel_noise_density, b.noise.accel_noise_density);
  EXPECT_EQ(a.noise.accel_random_walk, b.noise.accel_random_walk);
  EXPECT_EQ(a.noise.gyro_noise_density, b.noise.gyro_noise_density);
  EXPECT_EQ(a.noise.gyro_random_walk, b.noise.gyro_random_walk);
}

}  // namespace longmap::io::testing
