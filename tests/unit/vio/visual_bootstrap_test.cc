#include "shared/vio/visual_bootstrap.h"

#include <gtest/gtest.h>

#include "shared/core/so3.h"
#include "tests/unit/vio/synthetic_vio_scene.h"

namespace longmap::vio {
namespace {

// The first two seconds of the synthetic figure-eight, 8 frames with the gyro's rotations.
struct BootstrapData {
  testing::Scene scene;
  std::vector<std::vector<std::unordered_map<uint64_t, Observation>>> observations;
  std::vector<Eigen::Quaterniond> q_V_I;
  std::vector<core::SE3> T_C0_C_true;  // camera 0 of each frame in camera 0 of the first
};

BootstrapData MakeData(bool stereo) {
  BootstrapData d;
  testing::SceneOptions options;
  options.stereo = stereo;
  options.duration_s = 2.0;
  d.scene = testing::MakeScene(options);
  const std::vector<int> frames = {0, 5, 11, 16, 22, 27, 33, 38};  // 2 s: the mono start
  const core::SE3& T_I_C = d.scene.rig.cameras[0].T_I_C;
  const core::SE3 T_C0_M = (d.scene.frames[0].truth.T_M_I * T_I_C).Inverse();
  core::TimeNs previous_t = 0;
  for (int f : frames) {
    const testing::SceneFrame& frame = d.scene.frames[f];
    std::vector<std::unordered_map<uint64_t, Observation>> obs(frame.observations.cameras.size());
    for (size_t c = 0; c < obs.size(); ++c) {
      for (const auto& o : frame.observations.cameras[c])
        obs[c][o.track_id] = {o.uv_px, o.sigma_px};
    }
    d.observations.push_back(obs);
    d.T_C0_C_true.push_back(T_C0_M * frame.truth.T_M_I * T_I_C);
    if (d.q_V_I.empty()) {
      d.q_V_I.push_back(Eigen::Quaterniond::Identity());
    } else {
      // Gyro integration with the bias unknown (zero): what the estimator has at this point.
      ImuPreintegration pre(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                            d.scene.rig.imu.noise);
      std::vector<sensors::ImuSample> samples;
      for (const auto& s : d.scene.imu) {
        if (s.t_ns >= previous_t && s.t_ns < frame.observations.t_ns) samples.push_back(s);
      }
      pre.IntegrateRange(samples, previous_t, frame.observations.t_ns);
      d.q_V_I.push_back((d.q_V_I.back() * pre.delta_q()).normalized());
    }
    previous_t = frame.observations.t_ns;
  }
  return d;
}

TEST(VisualBootstrap, StereoRecoversMetricRelativePoses) {
  const BootstrapData d = MakeData(/*stereo=*/true);
  const BootstrapResult r =
      BootstrapVisual(d.scene.rig, d.observations, d.q_V_I, BootstrapOptions{});
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.T_V_C.size(), d.T_C0_C_true.size());
  for (size_t k = 0; k < r.T_V_C.size(); ++k) {
    // ~3.5 m travelled, landmarks 6-25 m away seen with 0.7 px noise and a 0.11 m baseline.
    EXPECT_LT(core::TranslationDistance(r.T_V_C[k], d.T_C0_C_true[k]),
              /*max_position_error_m=*/0.06)
        << k;
    EXPECT_LT(core::RotationDistance(r.T_V_C[k], d.T_C0_C_true[k]), /*max_rotation_error_rad=*/0.01)
        << k;
  }
}

TEST(VisualBootstrap, MonoRecoversRelativePosesUpToScale) {
  const BootstrapData d = MakeData(/*stereo=*/false);
  const BootstrapResult r =
      BootstrapVisual(d.scene.rig, d.observations, d.q_V_I, BootstrapOptions{});
  ASSERT_TRUE(r.ok);
  const double scale = d.T_C0_C_true.back().t().norm() / r.T_V_C.back().t().norm();
  const double path_m = d.T_C0_C_true.back().t().norm();
  for (size_t k = 0; k < r.T_V_C.size(); ++k) {
    const Eigen::Vector3d p = scale * r.T_V_C[k].t();
    EXPECT_LT((p - d.T_C0_C_true[k].t()).norm(), /*max_position_error=*/0.03 * path_m) << k;
    EXPECT_LT(core::RotationDistance(r.T_V_C[k], d.T_C0_C_true[k]), /*max_rotation_error_rad=*/0.01)
        << k;
  }
}

}  // namespace
}  // namespace longmap::vio
