#pragma once

// IMU measurement and noise model. Noise densities are continuous-time (Kalibr / EuRoC convention):
// a white-noise sample at rate f has standard deviation density * sqrt(f); a bias random walk adds
// N(0, (random_walk^2) * dt) per step of dt seconds.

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

}  // namespace longmap::sensors
