#include "shared/vio/imu_preintegration.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "shared/core/so3.h"
#include "tests/testing/jacobian_check.h"
#include "tests/testing/pose_matchers.h"

namespace longmap::vio {
namespace {

const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

// An analytic motion with closed-form derivatives: p(t) and R(t) = Rz(alpha(t)) Ry(beta(t)),
// whose body rate is w = Ry(beta)^T (0, 0, alpha') + (0, beta', 0).
struct AnalyticMotion {
  Eigen::Vector3d Position(double t) const {
    return {2.0 * std::sin(0.5 * t), std::cos(0.7 * t), 0.2 * t};
  }
  Eigen::Vector3d Velocity(double t) const {
    return {std::cos(0.5 * t), -0.7 * std::sin(0.7 * t), 0.2};
  }
  Eigen::Vector3d Acceleration(double t) const {
    return {-0.5 * std::sin(0.5 * t), -0.49 * std::cos(0.7 * t), 0.0};
  }
  double Alpha(double t) const { return 0.3 * t + 0.2 * std::sin(t); }
  double AlphaDot(double t) const { return 0.3 + 0.2 * std::cos(t); }
  double Beta(double t) const { return 0.1 * std::sin(0.8 * t); }
  double BetaDot(double t) const { return 0.08 * std::cos(0.8 * t); }
  Eigen::Matrix3d Rotation(double t) const {
    return core::RotationZ(Alpha(t)) *
           Eigen::AngleAxisd(Beta(t), Eigen::Vector3d::UnitY()).toRotationMatrix();
  }
  Eigen::Vector3d BodyRate(double t) const {
    const Eigen::Matrix3d Ry = Eigen::AngleAxisd(Beta(t), Eigen::Vector3d::UnitY()).toRotationMatrix();
    return Ry.transpose() * Eigen::Vector3d(0, 0, AlphaDot(t)) + Eigen::Vector3d(0, BetaDot(t), 0);
  }
  NavState State(double t) const {
    NavState s;
    s.T_M_I = core::SE3(Rotation(t), Position(t));
    s.v_M = Velocity(t);
    return s;
  }
  // The measurement at t, with biases added; held over [t, t + dt) it is sampled at the middle.
  sensors::ImuSample Sample(double t, const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) const {
    sensors::ImuSample s;
    s.t_ns = core::SecondsToNs(t);
    s.gyro_radps = BodyRate(t) + bg;
    s.accel_mps2 = Rotation(t).transpose() * (Acceleration(t) - kGravity) + ba;
    return s;
  }
};

ImuPreintegration IntegrateMotion(const AnalyticMotion& m, double t0, double t1, double rate_hz,
                                  const Eigen::Vector3d& bg_true, const Eigen::Vector3d& ba_true,
                                  const Eigen::Vector3d& bg_lin, const Eigen::Vector3d& ba_lin) {
  ImuPreintegration pre(bg_lin, ba_lin, sensors::ImuNoise{});
  const int n = static_cast<int>(std::round((t1 - t0) * rate_hz));
  const double dt = (t1 - t0) / n;
  for (int k = 0; k < n; ++k) {
    // Sampling at the interval's midpoint makes the held-sample scheme second-order accurate.
    pre.Integrate(m.Sample(t0 + (k + 0.5) * dt, bg_true, ba_true), dt);
  }
  return pre;
}

TEST(ImuPreintegration, PredictsTheAnalyticMotionWithFirstOrderConvergence) {
  // Forster's scheme rotates each held acceleration by dR at the start of its step, so its error
  // is first order in the step: it must halve when the rate doubles, and be small at 2 kHz.
  const AnalyticMotion m;
  const Eigen::Vector3d bg(0.01, -0.02, 0.005);
  const Eigen::Vector3d ba(0.1, 0.05, -0.08);
  NavState i = m.State(1.0);
  i.gyro_bias = bg;
  i.accel_bias = ba;
  NavState truth = m.State(3.0);
  truth.gyro_bias = bg;
  truth.accel_bias = ba;
  std::vector<double> position_errors;
  for (double rate_hz : {1000.0, 2000.0, 4000.0}) {
    const ImuPreintegration pre = IntegrateMotion(m, 1.0, 3.0, rate_hz, bg, ba, bg, ba);
    EXPECT_NEAR(pre.dt_s(), 2.0, 1e-12);
    const NavState j = pre.Predict(i, kGravity);
    EXPECT_LT(core::RotationDistance(j.T_M_I, truth.T_M_I), /*max_rotation_rad=*/1e-7);
    position_errors.push_back(core::TranslationDistance(j.T_M_I, truth.T_M_I));
    // Predict and Residual agree: the predicted state has a zero residual.
    EXPECT_LT(pre.Residual(i, j, kGravity).norm(), 1e-9);
  }
  EXPECT_LT(position_errors[1], /*max_position_error_m=*/2e-4);
  EXPECT_NEAR(position_errors[0] / position_errors[1], 2.0, 0.2);
  EXPECT_NEAR(position_errors[1] / position_errors[2], 2.0, 0.2);
}

TEST(ImuPreintegration, IntegrateRangeHoldsEachSampleUntilTheNext) {
  sensors::ImuSample a;
  a.t_ns = 0;
  a.accel_mps2 = Eigen::Vector3d(1, 0, 0);
  sensors::ImuSample b = a;
  b.t_ns = 100'000'000;
  b.accel_mps2 = Eigen::Vector3d(3, 0, 0);
  ImuPreintegration pre(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), sensors::ImuNoise{});
  // From 50 ms to 250 ms: a for 50 ms, b for 150 ms.
  pre.IntegrateRange({a, b}, 50'000'000, 250'000'000);
  EXPECT_NEAR(pre.dt_s(), 0.2, 1e-12);
  EXPECT_NEAR(pre.delta_v().x(), 1.0 * 0.05 + 3.0 * 0.15, 1e-12);
  // dp = 1/2 a1 t1^2 + (a1 t1) t2 + 1/2 a2 t2^2.
  EXPECT_NEAR(pre.delta_p().x(), 0.5 * 0.05 * 0.05 + 0.05 * 0.15 + 0.5 * 3.0 * 0.15 * 0.15, 1e-12);
}

TEST(ImuPreintegration, BiasJacobiansMatchReintegration) {
  const AnalyticMotion m;
  const Eigen::Vector3d bg0(0.01, -0.02, 0.005);
  const Eigen::Vector3d ba0(0.1, 0.05, -0.08);
  const auto integrate = [&](const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) {
    return IntegrateMotion(m, 0.0, 0.5, 200.0, bg0, ba0, bg, ba);
  };
  const ImuPreintegration pre = integrate(bg0, ba0);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(3);
  const testing::VectorFunction rot_of_bg = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
    return core::LogSO3(pre.delta_q().conjugate() * integrate(bg0 + Eigen::Vector3d(d), ba0).delta_q());
  };
  EXPECT_TRUE(testing::JacobianMatches(pre.dR_dbg(), rot_of_bg, zero, 1e-6, 1e-4));
  const auto field = [&](bool velocity, bool gyro) -> testing::VectorFunction {
    return [&, velocity, gyro](const Eigen::VectorXd& d) -> Eigen::VectorXd {
      const Eigen::Vector3d dv(d);
      const ImuPreintegration p =
          gyro ? integrate(bg0 + dv, ba0) : integrate(bg0, ba0 + dv);
      return velocity ? p.delta_v() : p.delta_p();
    };
  };
  EXPECT_TRUE(testing::JacobianMatches(pre.dv_dbg(), field(true, true), zero, 1e-6, 1e-4));
  EXPECT_TRUE(testing::JacobianMatches(pre.dv_dba(), field(true, false), zero, 1e-6, 1e-4));
  EXPECT_TRUE(testing::JacobianMatches(pre.dp_dbg(), field(false, true), zero, 1e-6, 1e-4));
  EXPECT_TRUE(testing::JacobianMatches(pre.dp_dba(), field(false, false), zero, 1e-6, 1e-4));

  // First-order correction is close to a re-integration for a small bias change.
  const Eigen::Vector3d dbg(2e-3, -1e-3, 1e-3);
  const Eigen::Vector3d dba(2e-2, 1e-2, -1e-2);
  const ImuPreintegration re = integrate(bg0 + dbg, ba0 + dba);
  EXPECT_LT(core::AngularDistance(pre.CorrectedDeltaQ(bg0 + dbg), re.delta_q()), 1e-6);
  EXPECT_LT((pre.CorrectedDeltaV(bg0 + dbg, ba0 + dba) - re.delta_v()).norm(), 1e-5);
  EXPECT_LT((pre.CorrectedDeltaP(bg0 + dbg, ba0 + dba) - re.delta_p()).norm(), 1e-5);
}

// Applies the error state [dp, dphi, dv, dbg, dba] the Jacobians are defined for.
NavState Perturb(const NavState& s, const Eigen::VectorXd& d) {
  NavState out = s;
  out.T_M_I = core::SE3(s.T_M_I.q() * core::ExpSO3(d.segment<3>(3)), s.T_M_I.t() + d.segment<3>(0));
  out.v_M += d.segment<3>(6);
  out.gyro_bias += d.segment<3>(9);
  out.accel_bias += d.segment<3>(12);
  return out;
}

TEST(ImuPreintegration, ResidualJacobiansMatchNumeric) {
  const AnalyticMotion m;
  const Eigen::Vector3d bg0(0.01, -0.02, 0.005);
  const Eigen::Vector3d ba0(0.1, 0.05, -0.08);
  const ImuPreintegration pre = IntegrateMotion(m, 0.0, 0.4, 200.0, bg0, ba0, bg0, ba0);
  // States away from the truth and biases away from the linearization point, so every term of
  // the Jacobians (incl. the bias correction) is exercised.
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd di(15), dj(15);
  for (int k = 0; k < 15; ++k) {
    di[k] = 0.05 * normal(rng);
    dj[k] = 0.05 * normal(rng);
  }
  NavState i = m.State(0.0);
  i.gyro_bias = bg0;
  i.accel_bias = ba0;
  NavState j = m.State(0.4);
  i = Perturb(i, di);
  j = Perturb(j, dj);
  Matrix15d J_i, J_j;
  pre.Residual(i, j, kGravity, &J_i, &J_j);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(15);
  const testing::VectorFunction f_i = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
    return pre.Residual(Perturb(i, d), j, kGravity);
  };
  const testing::VectorFunction f_j = [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
    return pre.Residual(i, Perturb(j, d), kGravity);
  };
  EXPECT_TRUE(testing::JacobianMatches(J_i, f_i, zero, 1e-6, 1e-5));
  EXPECT_TRUE(testing::JacobianMatches(J_j, f_j, zero, 1e-6, 1e-5));
}

TEST(ImuPreintegration, CovarianceMatchesMonteCarlo) {
  // Preintegrate a noisy measurement stream many times; the spread of the errors
  // [Log(dR^T dR_noisy), dv_noisy - dv, dp_noisy - dp] must match the propagated covariance.
  const AnalyticMotion m;
  const double rate_hz = 200.0;
  const double dt = 1.0 / rate_hz;
  const int steps = 100;
  sensors::ImuNoise noise;
  noise.gyro_noise_density = 5e-3;  // larger than EuRoC so the test is far above round-off
  noise.accel_noise_density = 5e-2;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  ImuPreintegration clean(zero, zero, noise);
  std::vector<sensors::ImuSample> samples;
  for (int k = 0; k < steps; ++k) samples.push_back(m.Sample((k + 0.5) * dt, zero, zero));
  for (const auto& s : samples) clean.Integrate(s, dt);

  std::mt19937 rng(42);
  std::normal_distribution<double> normal;
  const double sigma_g = noise.gyro_noise_density / std::sqrt(dt);
  const double sigma_a = noise.accel_noise_density / std::sqrt(dt);
  const int runs = 4000;
  Matrix9d sample_cov = Matrix9d::Zero();
  for (int r = 0; r < runs; ++r) {
    ImuPreintegration noisy(zero, zero, noise);
    for (auto s : samples) {
      for (int a = 0; a < 3; ++a) {
        s.gyro_radps[a] += sigma_g * normal(rng);
        s.accel_mps2[a] += sigma_a * normal(rng);
      }
      noisy.Integrate(s, dt);
    }
    Eigen::Matrix<double, 9, 1> e;
    e.segment<3>(0) = core::LogSO3(clean.delta_q().conjugate() * noisy.delta_q());
    e.segment<3>(3) = noisy.delta_v() - clean.delta_v();
    e.segment<3>(6) = noisy.delta_p() - clean.delta_p();
    sample_cov += e * e.transpose() / runs;
  }
  const Matrix9d& predicted = clean.covariance();
  for (int k = 0; k < 9; ++k) {
    // 4000 runs: the relative standard error of a variance is sqrt(2 / 4000) ~= 2.2%.
    EXPECT_NEAR(sample_cov(k, k) / predicted(k, k), 1.0, 0.1) << "diagonal entry " << k;
  }
  // The v-p correlation is strong and must be reproduced too.
  for (int a = 0; a < 3; ++a) {
    const double rho_pred = predicted(3 + a, 6 + a) / std::sqrt(predicted(3 + a, 3 + a) * predicted(6 + a, 6 + a));
    const double rho_mc = sample_cov(3 + a, 6 + a) / std::sqrt(sample_cov(3 + a, 3 + a) * sample_cov(6 + a, 6 + a));
    EXPECT_NEAR(rho_mc, rho_pred, 0.05) << "axis " << a;
  }
}

TEST(ImuPreintegration, InformationIsTheInverseCovariance) {
  const AnalyticMotion m;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const ImuPreintegration pre = IntegrateMotion(m, 0.0, 0.1, 200.0, zero, zero, zero, zero);
  const Matrix15d info = pre.Information();
  EXPECT_LT((info.topLeftCorner<9, 9>() * pre.covariance() - Matrix9d::Identity()).norm(), 1e-6);
  const sensors::ImuNoise noise;
  EXPECT_NEAR(info(9, 9), 1.0 / (noise.gyro_random_walk * noise.gyro_random_walk * 0.1), 1e-3 * info(9, 9));
}

TEST(ImuPreintegration, SqrtInformationWhitensAWellSampledSpan) {
  const AnalyticMotion m;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  // A camera period at 200 Hz: 10 samples, what every frame of a normal run sees.
  const ImuPreintegration pre = IntegrateMotion(m, 0.0, 0.05, 200.0, zero, zero, zero, zero);
  const core::Expected<Matrix15d> U = pre.SqrtInformation();
  ASSERT_TRUE(U.ok()) << U.status().ToString();
  EXPECT_LT((U->transpose() * *U - pre.Information()).norm(), 1e-9 * pre.Information().norm());
  // Two samples are enough: their noises drive dv and dp differently.
  EXPECT_TRUE(IntegrateMotion(m, 0.0, 0.01, 200.0, zero, zero, zero, zero).SqrtInformation().ok());
}

TEST(ImuPreintegration, SqrtInformationRefusesASingleSampleSpan) {
  // A frame period held by one sample (the IMU missed a frame period, e.g. a looped replay's seam
  // right after a keyframe): one Euler step drives dv and dp by the same 3 noise values, so the
  // [dphi, dv, dp] covariance has rank 6 and no information exists. Any motion, any step.
  const AnalyticMotion m;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (const double t : {0.0, 0.7, 2.3}) {
    for (const double dt_s : {0.005, 0.05, 0.2}) {
      ImuPreintegration pre(zero, zero, sensors::ImuNoise{});
      pre.Integrate(m.Sample(t, zero, zero), dt_s);
      const core::Expected<Matrix15d> U = pre.SqrtInformation();
      EXPECT_FALSE(U.ok()) << "t " << t << " s, dt " << dt_s << " s";
      if (!U.ok()) {
        EXPECT_EQ(U.status().code(), core::StatusCode::kInvalidArgument);
      }
    }
  }
}

TEST(ImuPreintegration, SqrtInformationRefusesEmptyAndNonFiniteSpans) {
  const AnalyticMotion m;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  EXPECT_FALSE(ImuPreintegration(zero, zero, sensors::ImuNoise{}).SqrtInformation().ok());
  // Biases of a diverged solve.
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  EXPECT_FALSE(IntegrateMotion(m, 0.0, 0.05, 200.0, zero, zero, zero, nan).SqrtInformation().ok());
  EXPECT_FALSE(IntegrateMotion(m, 0.0, 0.05, 200.0, zero, zero, nan, zero).SqrtInformation().ok());
}

}  // namespace
}  // namespace longmap::vio
