#include "shared/vio/initialization.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "shared/core/so3.h"
#include "tests/unit/vio/synthetic_vio_scene.h"

namespace longmap::vio {
namespace {

constexpr double kG = 9.81;

TEST(StaticInit, RecoversGravityDirectionAndGyroBias) {
  // A still IMU tilted by roll 0.2 rad and pitch -0.1 rad, with EuRoC noise.
  const Eigen::Matrix3d R_M_I =
      core::RotationZ(0.7) * Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitY()).toRotationMatrix() *
      Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d bg(0.01, -0.02, 0.015);
  const sensors::ImuNoise noise;
  const double rate_hz = 200.0;
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<sensors::ImuSample> samples;
  for (int k = 0; k < 200; ++k) {
    sensors::ImuSample s;
    s.t_ns = k * 5'000'000;
    s.accel_mps2 = R_M_I.transpose() * Eigen::Vector3d(0, 0, kG);
    s.gyro_radps = bg;
    for (int a = 0; a < 3; ++a) {
      s.accel_mps2[a] += noise.accel_noise_density * std::sqrt(rate_hz) * n(rng);
      s.gyro_radps[a] += noise.gyro_noise_density * std::sqrt(rate_hz) * n(rng);
    }
    samples.push_back(s);
  }
  const StaticInitResult r = InitializeStatic(samples, kG);
  ASSERT_TRUE(r.still);
  // Gravity direction: the estimated "up" of the body equals the true one.
  const Eigen::Vector3d up_true = R_M_I.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_est = r.q_M_I.conjugate() * Eigen::Vector3d::UnitZ();
  EXPECT_LT(std::acos(std::min(1.0, up_true.dot(up_est))), /*max_tilt_error_rad=*/1e-3);
  EXPECT_NEAR(core::YawOf(r.q_M_I.toRotationMatrix()), 0.0, 1e-9);
  // 200 samples of sigma 2.4e-3 rad/s: the mean is within ~2e-4 rad/s.
  EXPECT_LT((r.gyro_bias - bg).norm(), /*max_gyro_bias_error_radps=*/1e-3);
}

TEST(StaticInit, RejectsMotionAndTooFewSamples) {
  std::vector<sensors::ImuSample> samples;
  for (int k = 0; k < 200; ++k) {
    sensors::ImuSample s;
    s.t_ns = k * 5'000'000;
    s.accel_mps2 = Eigen::Vector3d(2.0 * std::sin(0.1 * k), 0.0, kG);  // shaking
    samples.push_back(s);
  }
  EXPECT_FALSE(InitializeStatic(samples, kG).still);
  samples.resize(10);
  for (auto& s : samples) s.accel_mps2 = Eigen::Vector3d(0, 0, kG);
  EXPECT_FALSE(InitializeStatic(samples, kG).still);  // below min_samples
}

// Frames of the synthetic figure-eight, their exact camera poses in a visual frame V (rotated,
// shifted and, for mono, scaled), and noisy biased IMU between them.
struct AlignmentData {
  std::vector<core::SE3> T_V_C;
  std::vector<ImuPreintegration> preintegrations;
  std::vector<NavState> truth;
  core::SE3 T_I_C;
};

AlignmentData MakeAlignmentData(double visual_scale, const Eigen::Vector3d& bg,
                                const Eigen::Vector3d& ba = Eigen::Vector3d::Zero()) {
  testing::SceneOptions options;
  options.duration_s = 3.0;
  options.stereo = false;
  options.gyro_bias0 = bg;
  options.accel_bias0 = ba;
  options.bias_random_walk = false;
  options.num_landmarks = 10;
  const testing::Scene scene = testing::MakeScene(options);
  AlignmentData d;
  d.T_I_C = scene.rig.cameras[0].T_I_C;
  const core::SE3 T_V_M(core::ExpSO3(Eigen::Vector3d(0.3, -0.5, 1.0)), Eigen::Vector3d(4, -2, 1));
  // 0.25 s apart, 2 s in all: the mono start's window.
  std::vector<int> frames = {0, 5, 10, 15, 20, 25, 30, 35, 39};
  for (size_t k = 0; k < frames.size(); ++k) {
    const testing::SceneFrame& f = scene.frames[frames[k]];
    d.truth.push_back(f.truth);
    const core::SE3 T_V_C = T_V_M * f.truth.T_M_I * d.T_I_C;
    d.T_V_C.push_back(core::SE3(T_V_C.q(), T_V_C.t() / visual_scale));
    if (k == 0) continue;
    ImuPreintegration pre(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), scene.rig.imu.noise);
    std::vector<sensors::ImuSample> samples;
    const core::TimeNs t0 = scene.frames[frames[k - 1]].observations.t_ns;
    const core::TimeNs t1 = f.observations.t_ns;
    for (const auto& s : scene.imu) {
      if (s.t_ns >= t0 && s.t_ns < t1) samples.push_back(s);
    }
    pre.IntegrateRange(samples, t0, t1);
    d.preintegrations.push_back(pre);
  }
  return d;
}

void ExpectAlignedToTruth(const AlignmentData& d, const AlignmentResult& r,
                          const Eigen::Vector3d& bg, double max_speed_error_mps = 0.05) {
  ASSERT_TRUE(r.ok);
  EXPECT_LT((r.gyro_bias - bg).norm(), /*max_gyro_bias_error_radps=*/2e-3);
  ASSERT_EQ(r.states_M.size(), d.truth.size());
  for (size_t k = 0; k < d.truth.size(); ++k) {
    // Gravity direction: roll and pitch of every body match the truth (M is gravity aligned in
    // both), and speeds match.
    const Eigen::Vector3d up_true = d.truth[k].T_M_I.q().conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d up_est = r.states_M[k].T_M_I.q().conjugate() * Eigen::Vector3d::UnitZ();
    EXPECT_LT(std::acos(std::min(1.0, up_true.dot(up_est))), /*max_tilt_error_rad=*/0.02) << k;
    EXPECT_NEAR(r.states_M[k].v_M.norm(), d.truth[k].v_M.norm(), max_speed_error_mps) << k;
  }
  EXPECT_LT(r.states_M[0].T_M_I.t().norm(), 1e-9);
  EXPECT_NEAR(r.g_V.norm(), kG, 1e-9);
}

TEST(VisualInertialAlignment, RecoversGravityGyroBiasAndScaleForMono) {
  const Eigen::Vector3d bg(0.01, -0.008, 0.012);
  const double visual_scale = 3.7;  // vision's unit is 3.7 m
  const AlignmentData d = MakeAlignmentData(visual_scale, bg);
  const AlignmentResult r = AlignVisualInertial(d.T_V_C, d.T_I_C, d.preintegrations, kG);
  ExpectAlignedToTruth(d, r, bg);
  EXPECT_NEAR(r.scale, visual_scale, /*max_scale_error=*/0.02 * visual_scale);
  EXPECT_LT(r.scale_relative_sigma, 0.03);
}

TEST(VisualInertialAlignment, AnUnknownAccelBiasCostsMonoScaleOnASmoothStart) {
  // The figure-eight's first 2 s accelerate by ~0.5 m/s^2; an EuRoC-like accel bias of
  // 0.09 m/s^2, of which only the part along gravity is separable from tilt in so short a window,
  // leaves several percent of scale error even with exact visual poses. This states the limit
  // (the window's joint optimization then converges the scale, see vio_estimator_test).
  const Eigen::Vector3d bg(0.01, -0.008, 0.012);
  const Eigen::Vector3d ba(0.05, -0.04, 0.06);
  const double visual_scale = 3.7;
  const AlignmentData d = MakeAlignmentData(visual_scale, bg, ba);
  const AlignmentResult r = AlignVisualInertial(d.T_V_C, d.T_I_C, d.preintegrations, kG);
  ExpectAlignedToTruth(d, r, bg, /*max_speed_error_mps=*/0.25);
  EXPECT_NEAR(r.scale, visual_scale, /*max_scale_error=*/0.1 * visual_scale);
  // The bias component along gravity (body z, the rig is nearly level) is recovered.
  EXPECT_NEAR(r.accel_bias.z(), ba.z(), /*max_accel_bias_error_mps2=*/0.025);
}

TEST(VisualInertialAlignment, StereoKeepsTheMetricScale) {
  const Eigen::Vector3d bg(-0.02, 0.01, 0.005);
  const AlignmentData d = MakeAlignmentData(1.0, bg);
  AlignmentOptions options;
  options.estimate_scale = false;
  const AlignmentResult r = AlignVisualInertial(d.T_V_C, d.T_I_C, d.preintegrations, kG, options);
  ExpectAlignedToTruth(d, r, bg);
  EXPECT_EQ(r.scale, 1.0);
}

TEST(VisualInertialAlignment, GyroBiasFromRotationsAlone) {
  const Eigen::Vector3d bg(0.02, -0.015, 0.01);
  const AlignmentData d = MakeAlignmentData(1.0, bg);
  std::vector<Eigen::Quaterniond> q_V_I;
  for (const auto& T : d.T_V_C) q_V_I.push_back(T.q() * d.T_I_C.q().conjugate());
  EXPECT_LT((EstimateGyroBias(q_V_I, d.preintegrations) - bg).norm(), 2e-3);
}

}  // namespace
}  // namespace longmap::vio
