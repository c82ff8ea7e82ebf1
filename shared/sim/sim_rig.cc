#include "shared/sim/sim_rig.h"

#include <vector>

#include "shared/core/check.h"

namespace longmap::sim {
namespace {

core::SE3 PoseRowMajor(const std::vector<double>& v) {
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) T(r, c) = v[static_cast<size_t>(4 * r + c)];
  }
  return core::SE3::FromMatrix(T);
}

}  // namespace

sensors::Rig DefaultSimRig(bool stereo) {
  sensors::Rig rig;
  rig.label = "sim";
  // Camera axes in the body: x_C = -y_I, y_C = -z_I, z_C = x_I, then small mounting errors.
  const core::SE3 T_I_C0 = PoseRowMajor(
      {0.004399756232, 0.005205324995, 0.999976773099, 0.02, -0.999965952163, 0.007004039414,
       0.004363249474, 0.055, -0.006981164601, -0.999961923287, 0.005235963831, 0.005, 0, 0, 0, 1});
  const core::SE3 T_I_C1 =
      PoseRowMajor({-0.005214609181, -0.006126770365, 0.999967634744, 0.021, -0.999980311635,
                    -0.003458619277, -0.005235866140, -0.055, 0.003490586287, -0.999975250013,
                    -0.006108614391, 0.004, 0, 0, 0, 1});
  auto cam0 = sensors::Camera::Create(
      sensors::CameraModelType::kPinholeRadtan, 752, 480,
      {458.654, 457.296, 367.215, 248.375, -0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
  auto cam1 = sensors::Camera::Create(
      sensors::CameraModelType::kPinholeRadtan, 752, 480,
      {457.587, 456.134, 379.999, 255.238, -0.28368365, 0.07451284, -0.00010473, -3.55590700e-05});
  LONGMAP_CHECK(cam0.ok() && cam1.ok(), "default sim cameras must be valid");
  rig.cameras.push_back(sensors::RigCamera{"cam0", *cam0, T_I_C0, 20.0});
  if (stereo) rig.cameras.push_back(sensors::RigCamera{"cam1", *cam1, T_I_C1, 20.0});
  rig.imu = sensors::ImuCalibration{};  // ADIS16448 densities, 200 Hz, g = 9.81
  return rig;
}

sensors::Rig HalfResolutionSimRig(bool stereo) {
  sensors::Rig rig = DefaultSimRig(stereo);
  for (sensors::RigCamera& c : rig.cameras) {
    std::vector<double> p = c.camera.params();
    p[0] /= 2.0;
    p[1] /= 2.0;
    p[2] = (p[2] + 0.5) / 2.0 - 0.5;
    p[3] = (p[3] + 0.5) / 2.0 - 0.5;
    auto half =
        sensors::Camera::Create(c.camera.type(), c.camera.width() / 2, c.camera.height() / 2, p);
    LONGMAP_CHECK(half.ok(), "the half-resolution sim cameras must be valid");
    c.camera = *half;
  }
  return rig;
}

}  // namespace longmap::sim
