#pragma once

// IMU measurement and noise model. Noise densities are continuous-time (Kalibr / EuRoC convention):
// a white-noise sample at rate f has standard deviation density * sqrt(f); a bias random walk adds
// N(0, (random_walk^2) * dt) per step of dt seconds.

#include <string>

#include <Eigen/Core>

#include "shared/core/status.h"
#include "shared/core/time.h"

namespace longmap::sensors {

struct ImuSample {
  core::TimeNs t_ns = 0;
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  // specific force in the IMU frame
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();  // angular rate in the IMU frame
};

// Defaults: the ADIS16448 of the EuRoC MAV datasets (its imu0/sensor.yaml).
struct ImuNoise {
  double accel_noise_density = 2.0e-3;    // m/s^2/sqrt(Hz)
  double accel_random_walk = 3.0e-3;      // m/s^3/sqrt(Hz)
  double gyro_noise_density = 1.6968e-4;  // rad/s/sqrt(Hz)
  double gyro_random_walk = 1.9393e-5;    // rad/s^2/sqrt(Hz)

  core::Status Validate() const;  // all finite and > 0
};

struct ImuCalibration {
  std::string label = "imu0";
  double rate_hz = 200.0;          // nominal sample rate
  double gravity_mps2 = 9.81;      // magnitude of gravity where the data was recorded
  ImuNoise noise;

  core::Status Validate() const;
};

// Discrete-time noise from the continuous-time densities above. A white-noise density sigma_c
// (unit/sqrt(Hz)) sampled at f Hz averages the continuous noise over dt = 1/f, giving
//   sigma_d = sigma_c / sqrt(dt) = sigma_c * sqrt(f)      (unit)
// while a random walk driven by white noise of density sigma_b moves over dt by
//   sigma_step = sigma_b * sqrt(dt)                        (unit of the bias)
// so its variance after T seconds is sigma_b^2 * T whatever the rate (Kalibr's IMU noise model,
// Trawny and Roumeliotis 2005). Both need density >= 0 and rate/dt > 0: LONGMAP_CHECKed.
double WhiteNoiseSigma(double noise_density, double rate_hz);
double RandomWalkStepSigma(double random_walk, double dt_s);

// The four discrete sigmas of one IMU sample step at rate_hz (dt = 1 / rate_hz).
struct ImuDiscreteNoise {
  double accel_sigma_mps2 = 0.0;            // white noise of one accelerometer sample
  double gyro_sigma_radps = 0.0;            // white noise of one gyroscope sample
  double accel_bias_step_sigma_mps2 = 0.0;  // accelerometer bias change per sample
  double gyro_bias_step_sigma_radps = 0.0;  // gyroscope bias change per sample
};
ImuDiscreteNoise DiscretizeImuNoise(const ImuNoise& noise, double rate_hz);

}  // namespace longmap::sensors
