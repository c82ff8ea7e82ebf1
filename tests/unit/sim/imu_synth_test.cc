// Synthesized IMU against ground truth: integrating the noise-free samples of a 60 s walk must
// reproduce the trajectory, and the noise must have the configured densities.

#include <gtest/gtest.h>

#include <cmath>

#include "shared/core/so3.h"
#include "shared/sim/imu_synth.h"
#include "shared/sim/walk_trajectory.h"

namespace longmap::sim {
namespace {

// A walk around a 20 m x 14 m block and on: corners, a start from standing, gait and hand motion.
WalkTrajectory SixtySecondWalk() {
  const std::vector<Eigen::Vector2d> route = {{0, 0}, {20, 0}, {20, 14}, {0, 14}, {0, 0}, {20, 0}};
  return *WalkTrajectory::Create(route, 60.0, WalkOptions{}, 3);
}

struct State {
  Eigen::Quaterniond q;
  Eigen::Vector3d v, p;
};

// One 4th-order step over [t, t + h] from the samples at t, t + h/2 and t + h:
//   rotation: 4th-order Magnus, Omega = h/6 (w0 + 4 wm + w1) + h^2/12 w0 x w1 (body rates,
//     R' = R hat(w)); the midpoint rotation from the quadratic through the three rates,
//     int_0^{h/2} w = h/24 (5 w0 + 8 wm - w1), plus its commutator term;
//   velocity: Simpson on a = R f + g; position: p1 = p0 + h v0 + h^2/6 (a0 + 2 am), exact for a
//     quadratic a.
State Step(const State& s, const sensors::ImuSample& m0, const sensors::ImuSample& mm,
           const sensors::ImuSample& m1, double h, const Eigen::Vector3d& g_W) {
  const Eigen::Vector3d& w0 = m0.gyro_radps;
  const Eigen::Vector3d& wm = mm.gyro_radps;
  const Eigen::Vector3d& w1 = m1.gyro_radps;
  const Eigen::Vector3d omega_half =
      h / 24.0 * (5.0 * w0 + 8.0 * wm - w1) + (0.25 * h * h / 12.0) * w0.cross(wm);
  const Eigen::Vector3d omega = h / 6.0 * (w0 + 4.0 * wm + w1) + (h * h / 12.0) * w0.cross(w1);
  const Eigen::Quaterniond q_mid = (s.q * core::ExpSO3(omega_half)).normalized();
  State out;
  out.q = (s.q * core::ExpSO3(omega)).normalized();
  const Eigen::Vector3d a0 = s.q * m0.accel_mps2 + g_W;
  const Eigen::Vector3d am = q_mid * mm.accel_mps2 + g_W;
  const Eigen::Vector3d a1 = out.q * m1.accel_mps2 + g_W;
  out.v = s.v + h / 6.0 * (a0 + 4.0 * am + a1);
  out.p = s.p + h * s.v + h * h / 6.0 * (a0 + 2.0 * am);
  return out;
}

TEST(ImuSynthTest, IntegratingNoiseFreeImuReproducesTheSixtySecondGroundTruth) {
  const WalkTrajectory walk = SixtySecondWalk();
  sensors::ImuCalibration imu;
  ImuSynthOptions options;
  options.add_noise = false;
  const ImuData data = SynthesizeImu(walk, imu, 1'000'000'000, options, 1);
  ASSERT_EQ(data.samples.size(), 12001u);
  const Eigen::Vector3d g_W(0.0, 0.0, -imu.gravity_mps2);
  State s{data.ground_truth[0].T_W_I.q(), data.ground_truth[0].v_W, data.ground_truth[0].T_W_I.t()};
  const double h = 2.0 / imu.rate_hz;
  double max_position_error_m = 0.0, max_rotation_error_deg = 0.0, path_m = 0.0;
  for (size_t k = 0; k + 2 < data.samples.size(); k += 2) {
    s = Step(s, data.samples[k], data.samples[k + 1], data.samples[k + 2], h, g_W);
    const GroundTruthSample& gt = data.ground_truth[k + 2];
    path_m += (gt.T_W_I.t() - data.ground_truth[k].T_W_I.t()).norm();
    max_position_error_m = std::max(max_position_error_m, (s.p - gt.T_W_I.t()).norm());
    max_rotation_error_deg =
        std::max(max_rotation_error_deg, core::AngularDistance(s.q, gt.T_W_I.q()) * 180.0 / M_PI);
  }
  EXPECT_LT(max_position_error_m, /*max_position_error_m=*/0.01);
  EXPECT_LT(max_rotation_error_deg, /*max_rotation_error_deg=*/0.1);
  // The walk really went somewhere (round the block): not a trivially small motion.
  EXPECT_GT(path_m, 65.0);
}

TEST(ImuSynthTest, StaticImuMeasuresGravityInTheBodyFrame) {
  const core::SE3 T_W_I(core::ExpSO3(Eigen::Vector3d(0.3, -0.2, 1.0)), Eigen::Vector3d(1, 2, 3));
  const StaticTrajectory still(T_W_I, 1.0);
  ImuSynthOptions options;
  options.add_noise = false;
  const ImuData data = SynthesizeImu(still, sensors::ImuCalibration{}, 0, options, 1);
  ASSERT_EQ(data.samples.size(), 201u);
  const Eigen::Vector3d expected = T_W_I.q().conjugate() * Eigen::Vector3d(0, 0, 9.81);
  EXPECT_LT((data.samples[100].accel_mps2 - expected).norm(), 1e-12);
  EXPECT_LT(data.samples[100].gyro_radps.norm(), 1e-15);
  EXPECT_EQ(data.samples[200].t_ns, 1'000'000'000);
}

// Overlapping Allan variance of a series at cluster size m samples of period dt.
double AllanVariance(const std::vector<double>& x, int m) {
  std::vector<double> cumulative(x.size() + 1, 0.0);
  for (size_t k = 0; k < x.size(); ++k) cumulative[k + 1] = cumulative[k] + x[k];
  double sum = 0.0;
  size_t n = 0;
  const size_t mm = static_cast<size_t>(m);
  for (size_t k = 0; k + 2 * mm <= x.size(); ++k) {
    const double a = (cumulative[k + mm] - cumulative[k]) / m;
    const double b = (cumulative[k + 2 * mm] - cumulative[k + mm]) / m;
    sum += (b - a) * (b - a);
    ++n;
  }
  return 0.5 * sum / static_cast<double>(n);
}

TEST(ImuSynthTest, NoiseMatchesTheConfiguredDensitiesInAnAllanAnalysis) {
  // One hour standing still: the Allan variance of white noise N and bias random walk K is
  // sigma^2(tau) = N^2 / tau + K^2 tau / 3; check it where each term dominates.
  const StaticTrajectory still(core::SE3(), 3600.0);
  sensors::ImuCalibration imu;
  const ImuData data = SynthesizeImu(still, imu, 0, ImuSynthOptions{}, 11);
  const double dt = 1.0 / imu.rate_hz;
  struct Channel {
    const char* name;
    double white, walk;
    bool accel;
  };
  for (const Channel& c :
       {Channel{"gyro", imu.noise.gyro_noise_density, imu.noise.gyro_random_walk, false},
        Channel{"accel", imu.noise.accel_noise_density, imu.noise.accel_random_walk, true}}) {
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<double> x;
      x.reserve(data.samples.size());
      for (const sensors::ImuSample& s : data.samples) {
        x.push_back(c.accel ? s.accel_mps2[axis] : s.gyro_radps[axis]);
      }
      for (const double tau : {dt, 0.1, 60.0}) {
        const int m = static_cast<int>(std::lround(tau / dt));
        const double expected = c.white * c.white / tau + c.walk * c.walk * tau / 3.0;
        const double measured = AllanVariance(x, m);
        // Allan deviation within 12 % (an hour holds 60 clusters of 60 s: the estimate itself
        // scatters by ~7 % there).
        EXPECT_NEAR(std::sqrt(measured), std::sqrt(expected), 0.12 * std::sqrt(expected))
            << c.name << " axis " << axis << " tau " << tau;
      }
      // The ground-truth bias is the random walk itself: increments over 1 s have variance K^2.
      double sum = 0.0;
      int n = 0;
      for (size_t k = 200; k < data.ground_truth.size(); k += 200) {
        const Eigen::Vector3d& b1 =
            c.accel ? data.ground_truth[k].accel_bias : data.ground_truth[k].gyro_bias;
        const Eigen::Vector3d& b0 =
            c.accel ? data.ground_truth[k - 200].accel_bias : data.ground_truth[k - 200].gyro_bias;
        sum += (b1[axis] - b0[axis]) * (b1[axis] - b0[axis]);
        ++n;
      }
      EXPECT_NEAR(std::sqrt(sum / n), c.walk, 0.05 * c.walk) << c.name << " axis " << axis;
    }
  }
}

TEST(ImuSynthTest, SameSeedSameSamplesOtherSeedOtherNoise) {
  const StaticTrajectory still(core::SE3(), 2.0);
  const ImuData a = SynthesizeImu(still, sensors::ImuCalibration{}, 0, ImuSynthOptions{}, 5);
  const ImuData b = SynthesizeImu(still, sensors::ImuCalibration{}, 0, ImuSynthOptions{}, 5);
  const ImuData c = SynthesizeImu(still, sensors::ImuCalibration{}, 0, ImuSynthOptions{}, 6);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (size_t k = 0; k < a.samples.size(); ++k) {
    ASSERT_EQ(a.samples[k].accel_mps2, b.samples[k].accel_mps2);
    ASSERT_EQ(a.samples[k].gyro_radps, b.samples[k].gyro_radps);
  }
  EXPECT_NE(a.samples[10].accel_mps2, c.samples[10].accel_mps2);
}

}  // namespace
}  // namespace longmap::sim
