#include "shared/sensors/imu.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace longmap::sensors {
namespace {

TEST(ImuNoise, EurocDefaultsAreValid) {
  EXPECT_TRUE(ImuNoise().Validate().ok());
  EXPECT_TRUE(ImuCalibration().Validate().ok());
}

TEST(ImuNoise, RejectsNonPositiveOrNonFiniteDensities) {
  ImuNoise noise;
  noise.accel_noise_density = -2e-3;
  EXPECT_EQ(noise.Validate().message(),
            "imu noise: accel_noise_density = -0.002: expected a finite number > 0");
  noise = ImuNoise();
  noise.accel_random_walk = 0.0;
  EXPECT_EQ(noise.Validate().message(),
            "imu noise: accel_random_walk = 0: expected a finite number > 0");
  noise = ImuNoise();
  noise.gyro_noise_density = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(noise.Validate().message(),
            "imu noise: gyro_noise_density = nan: expected a finite number > 0");
  noise = ImuNoise();
  noise.gyro_random_walk = std::numeric_limits<double>::infinity();
  EXPECT_EQ(noise.Validate().message(),
            "imu noise: gyro_random_walk = inf: expected a finite number > 0");
  EXPECT_EQ(noise.Validate().code(), core::StatusCode::kInvalidArgument);
}

TEST(ImuCalibration, RejectsBadFieldsNamingTheImu) {
  ImuCalibration imu;
  imu.rate_hz = 0.0;
  EXPECT_EQ(imu.Validate().message(), "imu 'imu0': rate_hz = 0: expected a finite number > 0");
  imu = ImuCalibration();
  imu.gravity_mps2 = -9.81;
  EXPECT_EQ(imu.Validate().message(),
            "imu 'imu0': gravity_mps2 = -9.81: expected a finite number > 0");
  imu = ImuCalibration();
  imu.label = "";
  EXPECT_EQ(imu.Validate().message(), "imu: label is empty");
  imu = ImuCalibration();
  imu.label = "adis16448";
  imu.noise.gyro_random_walk = -1.0;
  EXPECT_EQ(imu.Validate().message(),
            "imu 'adis16448': noise.gyro_random_walk = -1: expected a finite number > 0");
}

TEST(ImuDiscreteNoise, HandComputedEurocValues) {
  // ADIS16448 at 200 Hz (dt = 5 ms):
  //   accel white:  2.0e-3    * sqrt(200)   = 0.028284271247461901 m/s^2
  //   gyro white:   1.6968e-4 * sqrt(200)   = 0.0023996375726346676 rad/s
  //   accel bias:   3.0e-3    * sqrt(0.005) = 2.1213203435596426e-4 m/s^2 per step
  //   gyro bias:    1.9393e-5 * sqrt(0.005) = 1.3712921807550715e-06 rad/s per step
  const ImuDiscreteNoise d = DiscretizeImuNoise(ImuNoise(), 200.0);
  EXPECT_NEAR(d.accel_sigma_mps2, 0.028284271247461901, 1e-15);
  EXPECT_NEAR(d.gyro_sigma_radps, 0.0023996375726346676, 1e-15);
  EXPECT_NEAR(d.accel_bias_step_sigma_mps2, 2.1213203435596426e-4, 1e-17);
  EXPECT_NEAR(d.gyro_bias_step_sigma_radps, 1.3712921807550715e-06, 1e-19);
  EXPECT_DOUBLE_EQ(WhiteNoiseSigma(0.01, 400.0), 0.2);
  EXPECT_DOUBLE_EQ(RandomWalkStepSigma(0.01, 0.0025), 0.0005);
}

TEST(ImuDiscreteNoise, StatisticsDoNotDependOnTheRate) {
  // The continuous-time truth: over T = 1 s the mean of the white noise has variance
  // density^2 / T and the bias random walk has variance random_walk^2 * T, whatever the rate
  // the discrete sigmas are computed for.
  const double density = 2.0e-3;
  const double random_walk = 3.0e-3;
  const int trials = 2000;
  for (const double rate_hz : {100.0, 800.0}) {
    std::mt19937 rng(1234);
    std::normal_distribution<double> normal(0.0, 1.0);
    const int steps = static_cast<int>(rate_hz);  // 1 s
    const double white_sigma = WhiteNoiseSigma(density, rate_hz);
    const double step_sigma = RandomWalkStepSigma(random_walk, 1.0 / rate_hz);
    double sum_mean_sq = 0.0;
    double sum_bias_sq = 0.0;
    for (int t = 0; t < trials; ++t) {
      double sum = 0.0;
      double bias = 0.0;
      for (int k = 0; k < steps; ++k) {
        sum += white_sigma * normal(rng);
        bias += step_sigma * normal(rng);
      }
      const double mean = sum / steps;
      sum_mean_sq += mean * mean;
      sum_bias_sq += bias * bias;
    }
    // The sample variance of 2000 draws has a relative standard error of sqrt(2 / 2000) = 3.2%.
    EXPECT_NEAR(sum_mean_sq / trials / (density * density), 1.0, 0.12) << rate_hz;
    EXPECT_NEAR(sum_bias_sq / trials / (random_walk * random_walk), 1.0, 0.12) << rate_hz;
  }
}

}  // namespace
}  // namespace longmap::sensors
