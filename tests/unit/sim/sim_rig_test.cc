// config/sensors/sim.yaml is the default simulated rig, and the whole-rig file reader
// (io/euroc_rig_file.h) rejects malformed files with a message naming the file and key.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "shared/core/so3.h"
#include "shared/io/calibration.h"
#include "shared/sim/sim_rig.h"

namespace longmap::sim {
namespace {

const std::string kSourceDir = LONGMAP_SOURCE_DIR;

TEST(SimRigTest, ConfigFileEqualsTheDefaultRig) {
  const core::Expected<sensors::Rig> file =
      io::ReadRigCalibration(kSourceDir + "/config/sensors/sim.yaml");
  ASSERT_TRUE(file.ok()) << file.status().ToString();
  const sensors::Rig rig = DefaultSimRig(true);
  ASSERT_EQ(file->cameras.size(), rig.cameras.size());
  for (size_t c = 0; c < rig.cameras.size(); ++c) {
    EXPECT_EQ(file->cameras[c].label, rig.cameras[c].label);
    EXPECT_EQ(file->cameras[c].camera.params(), rig.cameras[c].camera.params());
    EXPECT_EQ(file->cameras[c].camera.width(), 752);
    EXPECT_LT((file->cameras[c].T_I_C.t() - rig.cameras[c].T_I_C.t()).norm(), 1e-12);
    EXPECT_LT(core::AngularDistance(file->cameras[c].T_I_C.q(), rig.cameras[c].T_I_C.q()), 1e-9);
  }
  EXPECT_DOUBLE_EQ(file->imu.noise.accel_noise_density, rig.imu.noise.accel_noise_density);
  EXPECT_DOUBLE_EQ(file->imu.noise.gyro_random_walk, rig.imu.noise.gyro_random_walk);
  // Stereo baseline of EuRoC, cameras looking along the body's x axis.
  EXPECT_NEAR((rig.cameras[0].T_I_C.t() - rig.cameras[1].T_I_C.t()).norm(), 0.11, 2e-3);
  EXPECT_GT((rig.cameras[0].T_I_C.R() * Eigen::Vector3d::UnitZ()).x(), 0.999);
}

TEST(SimRigTest, EurocConfigReadsInTheSameForm) {
  const core::Expected<sensors::Rig> euroc =
      io::ReadRigCalibration(kSourceDir + "/config/sensors/euroc.yaml");
  ASSERT_TRUE(euroc.ok()) << euroc.status().ToString();
  ASSERT_EQ(euroc->cameras.size(), 2u);
  EXPECT_NEAR((euroc->cameras[0].T_I_C.t() - euroc->cameras[1].T_I_C.t()).norm(), 0.110, 2e-3);
}

TEST(SimRigTest, UnknownKeyIsRejectedWithFileAndKey) {
  const std::string path = ::testing::TempDir() + "/sim_rig_bad.yaml";
  {
    std::ifstream in(kSourceDir + "/config/sensors/sim.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string key = "  rate_hz: 200\n";
    text.replace(text.find(key), key.size(), key + "  rate_hz_typo: 1\n");
    std::ofstream out(path);
    out << text;
  }
  const core::Expected<sensors::Rig> rig = io::ReadRigCalibration(path);
  ASSERT_FALSE(rig.ok());
  EXPECT_NE(rig.status().message().find(path), std::string::npos) << rig.status().message();
  EXPECT_NE(rig.status().message().find("imu0.rate_hz_typo"), std::string::npos)
      << rig.status().message();
  std::remove(path.c_str());
}

TEST(SimRigTest, HalfResolutionRigSeesEveryPointAtHalfThePixelCoordinates) {
  const sensors::Rig full = DefaultSimRig(true);
  const sensors::Rig half = HalfResolutionSimRig(true);
  ASSERT_EQ(half.cameras.size(), 2u);
  for (size_t c = 0; c < 2; ++c) {
    EXPECT_EQ(half.cameras[c].camera.width(), 376);
    EXPECT_EQ(half.cameras[c].camera.height(), 240);
    EXPECT_TRUE(half.cameras[c].T_I_C.t().isApprox(full.cameras[c].T_I_C.t()));
    // Pixel centres: a point at u in the full image is at (u + 0.5) / 2 - 0.5 in the half one.
    for (const Eigen::Vector3d& p_C :
         {Eigen::Vector3d(0.0, 0.0, 3.0), Eigen::Vector3d(0.8, -0.4, 2.0),
          Eigen::Vector3d(-1.1, 0.6, 4.0)}) {
      Eigen::Vector2d uv_full, uv_half;
      ASSERT_TRUE(full.cameras[c].camera.Project(p_C, &uv_full));
      ASSERT_TRUE(half.cameras[c].camera.Project(p_C, &uv_half));
      EXPECT_NEAR(uv_half.x(), (uv_full.x() + 0.5) / 2.0 - 0.5, 1e-9);
      EXPECT_NEAR(uv_half.y(), (uv_full.y() + 0.5) / 2.0 - 0.5, 1e-9);
    }
  }
  EXPECT_EQ(HalfResolutionSimRig(false).cameras.size(), 1u);
}

}  // namespace
}  // namespace longmap::sim
