#include "shared/sim/imu_synth.h"

#include <cmath>

#include "shared/sim/noise.h"

namespace longmap::sim {

core::Status ImuSynthOptions::Validate() const {
  if (!(accel_bias_sigma_mps2 >= 0.0 && gyro_bias_sigma_radps >= 0.0)) {
    return core::InvalidArgument("imu initial bias sigmas must be >= 0");
  }
  return core::Status::Ok();
}

ImuData SynthesizeImu(const Trajectory& trajectory, const sensors::ImuCalibration& imu,
                      core::TimeNs t0_ns, const ImuSynthOptions& options, uint64_t seed) {
  ImuData data;
  Rng rng(Hash(seed, 0x1EEu));
  auto gaussian3 = [&rng]() {
    return Eigen::Vector3d(rng.Gaussian(), rng.Gaussian(), rng.Gaussian());
  };
  const double period_s = 1.0 / imu.rate_hz;
  const sensors::ImuNoise& noise = imu.noise;
  Eigen::Vector3d b_a = Eigen::Vector3d::Zero(), b_g = Eigen::Vector3d::Zero();
  if (options.add_noise) {
    b_a = options.accel_bias_sigma_mps2 * gaussian3();
    b_g = options.gyro_bias_sigma_radps * gaussian3();
  }
  const Eigen::Vector3d g_W(0.0, 0.0, -imu.gravity_mps2);
  const double sqrt_dt = std::sqrt(period_s);
  for (int64_t k = 0;; ++k) {
    const core::TimeNs dt_ns = core::SecondsToNs(static_cast<double>(k) * period_s);
    const double t_s = core::NsToSeconds(dt_ns);
    if (t_s > trajectory.duration_s() + 1e-9) break;
    const TrajectoryState s = trajectory.Evaluate(t_s);
    sensors::ImuSample sample;
    sample.t_ns = t0_ns + dt_ns;
    sample.accel_mps2 = s.T_W_I.q().conjugate() * (s.a_W - g_W);
    sample.gyro_radps = s.omega_I;
    GroundTruthSample gt{sample.t_ns, s.T_W_I, s.v_W, b_g, b_a};
    if (options.add_noise) {
      sample.accel_mps2 += b_a + noise.accel_noise_density / sqrt_dt * gaussian3();
      sample.gyro_radps += b_g + noise.gyro_noise_density / sqrt_dt * gaussian3();
      b_a += noise.accel_random_walk * sqrt_dt * gaussian3();
      b_g += noise.gyro_random_walk * sqrt_dt * gaussian3();
    }
    data.samples.push_back(sample);
    data.ground_truth.push_back(gt);
  }
  return data;
}

}  // namespace longmap::sim
