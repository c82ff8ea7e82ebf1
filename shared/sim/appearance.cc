#include "shared/sim/appearance.h"

#include <cmath>
#include <string>

#include "shared/sim/noise.h"

namespace longmap::sim {

core::Status Appearance::Validate() const {
  if (!(change >= 0.0 && change <= 1.0)) {
    return core::InvalidArgument("appearance change must be in [0, 1], got " +
                                 std::to_string(change));
  }
  if (!(std::abs(sun_direction_W.norm() - 1.0) < 1e-6)) {
    return core::InvalidArgument("appearance sun_direction_W must be a unit vector");
  }
  if (!(sun_irradiance >= 0.0 && ambient_irradiance >= 0.0 && sky_radiance >= 0.0 && gain > 0.0 &&
        gamma > 0.0)) {
    return core::InvalidArgument("appearance irradiances must be >= 0 and gain, gamma > 0");
  }
  return core::Status::Ok();
}

Appearance Appearance::FromChange(double change, uint64_t seed) {
  Appearance a;
  a.change = change;
  // The reference sun of this city: a mid-morning sun from a seed-dependent azimuth.
  Rng rng(Hash(seed, 0x5u));
  const double azimuth0 = rng.Uniform(0.0, 2.0 * M_PI);
  const double elevation0 = 55.0 * M_PI / 180.0;
  // Later sessions: the sun moves round and down (an afternoon in another season), the sky gets
  // hazier (more ambient, less direct light), and the camera's tone curve differs.
  const double azimuth = azimuth0 + change * 110.0 * M_PI / 180.0;
  const double elevation = elevation0 - change * 30.0 * M_PI / 180.0;
  a.sun_direction_W = Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                      std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  a.sun_irradiance = 0.85 * (1.0 - 0.25 * change);
  a.ambient_irradiance = 0.42 * (1.0 + 0.2 * change);
  a.sky_radiance = 1.6 * (1.0 - 0.2 * change);
  a.gain = 1.0 - 0.3 * change;
  a.gamma = 1.0 + 0.35 * change;
  return a;
}

}  // namespace longmap::sim
