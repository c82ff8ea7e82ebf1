#include "shared/sensors/imu.h"

#include <cmath>
#include <string>

#include "shared/core/check.h"
#include "shared/core/text.h"

namespace longmap::sensors {
namespace {

core::Status CheckPositive(const std::string& context, const char* field, double value) {
  if (std::isfinite(value) && value > 0.0) return core::Status::Ok();
  return core::InvalidArgument(context + field + " = " + core::FormatDouble(value) +
                               ": expected a finite number > 0");
}

// `context` prefixes each field name: "imu noise: " alone, "imu 'imu0': noise." in a calibration.
core::Status ValidateNoise(const ImuNoise& n, const std::string& context) {
  LONGMAP_RETURN_IF_ERROR(CheckPositive(context, "accel_noise_density", n.accel_noise_density));
  LONGMAP_RETURN_IF_ERROR(CheckPositive(context, "accel_random_walk", n.accel_random_walk));
  LONGMAP_RETURN_IF_ERROR(CheckPositive(context, "gyro_noise_density", n.gyro_noise_density));
  LONGMAP_RETURN_IF_ERROR(CheckPositive(context, "gyro_random_walk", n.gyro_random_walk));
  return core::Status::Ok();
}

}  // namespace

core::Status ImuNoise::Validate() const { return ValidateNoise(*this, "imu noise: "); }

core::Status ImuCalibration::Validate() const {
  if (label.empty()) return core::InvalidArgument("imu: label is empty");
  const std::string context = "imu '" + label + "': ";
  LONGMAP_RETURN_IF_ERROR(CheckPositive(context, "rate_hz", rate_hz));
  LONGMAP_RETURN_IF_ERROR(CheckPositive(context, "gravity_mps2", gravity_mps2));
  return ValidateNoise(noise, context + "noise.");
}

double WhiteNoiseSigma(double noise_density, double rate_hz) {
  LONGMAP_CHECK(noise_density >= 0.0 && rate_hz > 0.0,
                "WhiteNoiseSigma(" + core::FormatDouble(noise_density) + ", " +
                    core::FormatDouble(rate_hz) + "): needs density >= 0 and rate > 0");
  return noise_density * std::sqrt(rate_hz);
}

double RandomWalkStepSigma(double random_walk, double dt_s) {
  LONGMAP_CHECK(random_walk >= 0.0 && dt_s > 0.0,
                "RandomWalkStepSigma(" + core::FormatDouble(random_walk) + ", " +
                    core::FormatDouble(dt_s) + "): needs random walk >= 0 and dt > 0");
  return random_walk * std::sqrt(dt_s);
}

ImuDiscreteNoise DiscretizeImuNoise(const ImuNoise& noise, double rate_hz) {
  LONGMAP_CHECK(rate_hz > 0.0, "DiscretizeImuNoise: rate_hz must be > 0");
  const double dt_s = 1.0 / rate_hz;
  ImuDiscreteNoise d;
  d.accel_sigma_mps2 = WhiteNoiseSigma(noise.accel_noise_density, rate_hz);
  d.gyro_sigma_radps = WhiteNoiseSigma(noise.gyro_noise_density, rate_hz);
  d.accel_bias_step_sigma_mps2 = RandomWalkStepSigma(noise.accel_random_walk, dt_s);
  d.gyro_bias_step_sigma_radps = RandomWalkStepSigma(noise.gyro_random_walk, dt_s);
  return d;
}

}  // namespace longmap::sensors
