#pragma once

// IMU measurements from a trajectory's analytic derivatives:
//   accel_I = R_W_I^T (a_W - g_W) + b_a + n_a,   g_W = (0, 0, -gravity)
//   gyro_I  = omega_I + b_g + n_g
// with the continuous-time densities of sensors::ImuNoise discretized at the sample period dt:
// white noise sigma = density / sqrt(dt), bias random walk b_{k+1} = b_k + rw * sqrt(dt) * N(0, 1).
// Ground truth (pose, velocity, biases) is kept for every sample, as EuRoC's.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "shared/core/se3.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/sensors/imu.h"
#include "shared/sim/trajectory.h"

namespace longmap::sim {

struct ImuSynthOptions {
  bool add_noise = true;                 // white noise and bias random walk; false: exact
  double accel_bias_sigma_mps2 = 0.05;   // sigma of the initial accelerometer bias per axis
  double gyro_bias_sigma_radps = 0.003;  // sigma of the initial gyroscope bias per axis

  core::Status Validate() const;
};

struct GroundTruthSample {
  core::TimeNs t_ns = 0;
  core::SE3 T_W_I;
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
};

struct ImuData {
  std::vector<sensors::ImuSample> samples;
  std::vector<GroundTruthSample> ground_truth;  // one per sample, same timestamps
};

// Samples at t0_ns + round(k * 1e9 / rate) over the trajectory's duration; trajectory time is
// seconds since t0_ns.
ImuData SynthesizeImu(const Trajectory& trajectory, const sensors::ImuCalibration& imu,
                      core::TimeNs t0_ns, const ImuSynthOptions& options, uint64_t seed);

}  // namespace longmap::sim
